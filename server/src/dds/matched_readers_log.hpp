// SPDX-License-Identifier: MIT
// A log line whenever the number of readers matched to one of mocapd's writers changes.
#pragma once

#include <spdlog/spdlog.h>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <string>
#include <utility>

namespace mocap::server {

/// Operators see a viewer or recorder come and go. It is also the only view of mocapd's own side of a
/// match: a client's reader matches mocapd's writer before that writer has matched the reader (discovery
/// runs both ways), and what mocapd publishes in between never reaches the client, so a client or test
/// that must not miss the start waits for this line ("TOPIC: N matched readers").
class MatchedReadersLog : public eprosima::fastdds::dds::DataWriterListener {
 public:
  explicit MatchedReadersLog(std::string topic) : topic_(std::move(topic)) {}

  // Fast DDS's event thread calls this; spdlog does not throw (its errors go to its error handler).
  void on_publication_matched(eprosima::fastdds::dds::DataWriter* /*writer*/,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& info) override {
    spdlog::info("{}: {} matched readers", topic_, info.current_count);
  }

 private:
  std::string topic_;
};

}  // namespace mocap::server
