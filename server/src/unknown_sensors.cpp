// SPDX-License-Identifier: MIT
#include "mocap/server/unknown_sensors.hpp"

#include <utility>

#include "mocap/text/names.hpp"

namespace mocap::server {

void UnknownSensors::record(std::string_view id) {
  const std::scoped_lock lock(mutex_);
  ++counts_.samples;
  counts_.last = text::escaped(id);
  if (ids_.contains(id)) return;
  if (ids_.size() >= capacity_) {
    ids_.erase(order_.front());
    order_.pop_front();
    ++counts_.forgotten;
  }
  ids_.emplace(id);
  order_.emplace_back(id);
  if (ids_logged_ == capacity_) {
    ++ids_not_logged_;
    return;
  }
  ++ids_logged_;
  news_.push_back("unknown sensor '" + counts_.last + "': its samples are counted and dropped");
}

void UnknownSensors::record_invalid(std::string_view id, const std::string& problem) {
  count_invalid(1, "sample with an invalid sensor id '" + text::escaped(id, 80) + "' (" + problem + ")");
}

void UnknownSensors::record_invalid_batch(std::string_view name, const std::string& problem,
                                          std::uint64_t samples) {
  const std::string named = name.empty() ? std::string() : " '" + text::escaped(name, 80) + "'";
  count_invalid(samples,
                "ImuBatch of " + std::to_string(samples) + " samples refused (" + problem + named + ")");
}

void UnknownSensors::count_invalid(std::uint64_t samples, const std::string& what) {
  const std::scoped_lock lock(mutex_);
  counts_.invalid += samples;
  if (invalid_logged_) {
    invalid_not_logged_ += samples;
    return;
  }
  invalid_logged_ = true;
  news_.push_back(what + ": dropped, and every other one is counted in ServerStatus.invalid_samples");
}

UnknownSensors::Counts UnknownSensors::counts() const {
  const std::scoped_lock lock(mutex_);
  return counts_;
}

std::vector<std::string> UnknownSensors::take_news(std::chrono::steady_clock::time_point now) {
  const std::scoped_lock lock(mutex_);
  auto news = std::exchange(news_, {});
  if (!news.empty() && !window_start_) window_start_ = now;
  if (window_start_ && now - *window_start_ >= kLogWindow) {
    if (ids_not_logged_ + invalid_not_logged_ > 0) {
      news.push_back(std::to_string(ids_not_logged_) + " more unknown sensor ids and " +
                     std::to_string(invalid_not_logged_) +
                     " more invalid samples were not logged in the last " +
                     std::to_string(kLogWindow.count()) + " s (ServerStatus counts every sample)");
    }
    window_start_.reset();
    ids_logged_ = 0;
    invalid_logged_ = false;
    ids_not_logged_ = 0;
    invalid_not_logged_ = 0;
  }
  return news;
}

}  // namespace mocap::server
