// SPDX-License-Identifier: MIT
#include "mocap/server/unknown_sensors.hpp"

#include <utility>

#include "mocap/server/names.hpp"

namespace mocap::server {

void UnknownSensors::record(std::string_view id) {
  const std::scoped_lock lock(mutex_);
  ++counts_.samples;
  counts_.last = escaped(id);
  if (ids_.contains(id)) return;
  if (ids_.size() >= capacity_) {
    ids_.erase(order_.front());
    order_.pop_front();
    ++counts_.forgotten;
  }
  ids_.emplace(id);
  order_.emplace_back(id);
  if (news_.size() < capacity_) {
    news_.push_back("unknown sensor '" + counts_.last + "': its samples are counted and dropped");
  }
}

void UnknownSensors::record_invalid(std::string_view id, const std::string& problem) {
  const std::scoped_lock lock(mutex_);
  ++counts_.invalid;
  if (invalid_reported_) return;
  invalid_reported_ = true;
  news_.push_back("sample with an invalid sensor id '" + escaped(id, 80) + "' (" + problem +
                  "): dropped, and every other one is counted in ServerStatus.invalid_samples");
}

UnknownSensors::Counts UnknownSensors::counts() const {
  const std::scoped_lock lock(mutex_);
  return counts_;
}

std::vector<std::string> UnknownSensors::take_news() {
  const std::scoped_lock lock(mutex_);
  invalid_reported_ = false;
  return std::exchange(news_, {});
}

}  // namespace mocap::server
