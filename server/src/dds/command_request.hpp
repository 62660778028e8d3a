// SPDX-License-Identifier: MIT
// A Command taken from mocap/v2/command, as the command handler takes it.
#pragma once

#include <fastrtps/rtps/common/Guid.h>

#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <string>

#include "Command.h"
#include "command_handler.hpp"
#include "mocap/dds/participant.hpp"

namespace mocap::server {

struct ReceivedCommand {
  CommandRequest request;  ///< views into the command: valid while it is
  eprosima::fastrtps::rtps::GUID_t writer;
};

ReceivedCommand received(const mocap::Command& command, const eprosima::fastdds::dds::SampleInfo& info);

/// With security, who holds the certificate of the command's writer's participant (as its identity token
/// announced it), for the log: ", certificate subject '…'". Empty without security. Only a participant
/// whose permissions grant mocap/v2/command gets this far.
std::string certificate_subject(const ReceivedCommand& command, dds::Participant& participant, bool security);

}  // namespace mocap::server
