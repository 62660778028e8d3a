// SPDX-License-Identifier: MIT
#include "status_report.hpp"

#include <string>

#include "conversions.hpp"

namespace mocap::server {

namespace {

void add_input_counters(mocap::ServerStatus& status, const StatusInputs& in) {
  status.unknown_sensor_samples(in.unknown.samples);
  status.last_unknown_sensor(in.unknown.last);
  status.unknown_sensors_forgotten(in.unknown.forgotten);
  status.invalid_samples(in.unknown.invalid);
  status.samples_lost(in.samples_lost);
  status.samples_rejected(in.samples_rejected);
  status.overloaded_turns(in.overloaded_turns);
}

void add_readers(mocap::ServerStatus& status, const StatusInputs& in) {
  status.segment_readers(in.segment_readers);
  status.segment_batch_readers(in.segment_batch_readers);
  status.skeleton_readers(in.skeleton_readers);
}

void add_actor_calibrations(mocap::ServerStatus& status, const StatusInputs& in) {
  for (const ActorStatusInputs& actor : in.actors) {
    mocap::ActorStatus wire;
    wire.actor(*actor.name);
    wire.calibration(to_wire(actor.calibration));
    wire.calibration_message(std::string(actor.calibration_message));
    status.actors().push_back(wire);
  }
}

void add_last_command(mocap::ServerStatus& status, const StatusInputs& in) {
  status.last_command_id(in.last_command_id);
  status.last_command_result(std::string(in.last_command_result));
  status.recording(in.recording);
  status.take(std::string(in.take));
}

void add_sensors(mocap::ServerStatus& status, const StatusInputs& in) {
  for (const ActorStatusInputs& actor : in.actors) {
    const FilterBank& bank = *actor.bank;
    for (std::size_t i = 0; i < bank.size(); ++i) {
      status.sensors().push_back(to_wire(bank.segment(i), *actor.name, bank.ingest(i), bank.diagnostics(i),
                                         actor.rates_hz[i], bank.stale(i, in.now_ns), bank.calibrated(i)));
    }
  }
}

}  // namespace

mocap::ServerStatus make_status(const StatusInputs& inputs) {
  mocap::ServerStatus status;
  status.server(std::string(inputs.server));
  status.wall_ns(inputs.wall_ns);
  add_input_counters(status, inputs);
  add_readers(status, inputs);
  add_actor_calibrations(status, inputs);
  add_last_command(status, inputs);
  add_sensors(status, inputs);
  return status;
}

std::span<const double> AcceptedRates::measure(const FilterBank& bank, double period_s) {
  accepted_at_last_.resize(bank.size(), 0);
  rates_.resize(bank.size());
  for (std::size_t i = 0; i < bank.size(); ++i) {
    const auto accepted_now = bank.ingest(i).counters().accepted;
    rates_[i] = period_s > 0.0 ? static_cast<double>(accepted_now - accepted_at_last_[i]) / period_s : 0.0;
    accepted_at_last_[i] = accepted_now;
  }
  return rates_;
}

}  // namespace mocap::server
