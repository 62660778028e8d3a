// SPDX-License-Identifier: MIT
// The hand-over of a reloaded configuration from any thread to the ingest thread, which applies it between
// two turns.
#pragma once

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <mutex>
#include <optional>
#include <utility>

#include "mocap/server/config.hpp"

namespace mocap::server {

class ReloadMailbox {
 public:
  /// Leaves `config` for the ingest thread (a later one replaces it) and wakes it. Any thread.
  void post(const ServerConfig& config) {
    {
      const std::lock_guard lock(mutex_);
      pending_ = config;
    }
    ready_.set_trigger_value(true);
  }
  /// The configuration posted since the last take, if any.
  std::optional<ServerConfig> take() {
    const std::lock_guard lock(mutex_);
    ready_.set_trigger_value(false);
    return std::exchange(pending_, std::nullopt);
  }
  /// Triggered while a configuration waits: for the ingest thread's WaitSet.
  [[nodiscard]] eprosima::fastdds::dds::GuardCondition& ready() { return ready_; }

 private:
  std::mutex mutex_;
  std::optional<ServerConfig> pending_;  ///< guarded by mutex_
  eprosima::fastdds::dds::GuardCondition ready_;
};

}  // namespace mocap::server
