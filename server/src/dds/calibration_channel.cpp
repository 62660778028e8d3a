// SPDX-License-Identifier: MIT
#include "calibration_channel.hpp"

#include "CalibrationPubSubTypes.h"
#include "mocap/dds/take.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/text/names.hpp"
#include "mocap/wire/wire.hpp"

namespace mocap::server {

dds::QosSpec CalibrationChannel::qos() {
  // 64 instances: (actor, strength) pairs of the daemons on one network, far more than a studio runs.
  return {.reliability = dds::Reliability::kReliable,
          .history = dds::History::kKeepLast,
          .depth = 1,
          .durability = dds::Durability::kTransientLocal,
          .max_instances = 64};
}

CalibrationChannel::CalibrationChannel(dds::Participant& participant, std::string server, std::string actor,
                                       int strength)
    : server_(std::move(server)),
      actor_(std::move(actor)),
      strength_(strength),
      writer_(participant.make_writer<mocap::PoseCalibrationPubSubType>(dds::kCalibrationTopic, qos())),
      reader_(participant.make_reader<mocap::PoseCalibrationPubSubType>(dds::kCalibrationTopic, qos())) {}

bool CalibrationChannel::publish(const Calibration& calibration) {
  auto wire = to_wire(calibration, actor_, server_, strength_);
  return writer_->write(&wire);
}

std::vector<StrongerCalibration> CalibrationChannel::take(std::vector<std::string>& problems) {
  std::vector<StrongerCalibration> out;
  dds::take_available<mocap::PoseCalibration>(*reader_, [&](const mocap::PoseCalibration& wire, const auto&) {
    if (view(wire.actor()) != actor_ || wire.strength() <= strength_) return;
    StrongerCalibration received{{}, text::escaped(view(wire.server())), wire.strength()};
    if (const auto problem = from_wire(wire, received.calibration)) {
      problems.push_back("calibration of " + received.server + " (strength " +
                         std::to_string(wire.strength()) + ") ignored: " + *problem);
      return;
    }
    out.push_back(std::move(received));
  });
  return out;
}

}  // namespace mocap::server
