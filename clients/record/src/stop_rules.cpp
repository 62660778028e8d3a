// SPDX-License-Identifier: MIT
#include "stop_rules.hpp"

#include <fstream>

namespace mocap::record {

StopWatch::Expired StopWatch::expired() const {
  const auto now = Clock::now();
  if (rules_.timeout_s > 0 && now - start_ > std::chrono::duration<double>(rules_.timeout_s)) {
    return Expired::kTimeout;
  }
  if (rules_.idle_s > 0 && last_ && now - *last_ > std::chrono::duration<double>(rules_.idle_s)) {
    return Expired::kIdle;
  }
  return Expired::kNo;
}

void StopWatch::ready(bool matched) {
  if (ready_ || !matched) return;
  ready_ = true;
  if (!rules_.ready_file.empty()) std::ofstream{rules_.ready_file} << "matched\n";
}

}  // namespace mocap::record
