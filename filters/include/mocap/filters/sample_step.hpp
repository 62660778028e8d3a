// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>

#include "mocap/filters/imu_sample.hpp"

namespace mocap::filters {

/// True when the accelerometer reading can be normalised.
inline bool has_accel(const ImuSample& s) { return s.acc_S.allFinite() && s.acc_S.squaredNorm() > 0.0; }

/// What a filter does with the next sample, decided from its stamp alone, the same way in every filter.
struct SampleStep {
  enum class Kind {
    kInitialise,  ///< first usable sample: set the orientation from accelerometer (and magnetometer)
    kSkip,        ///< unusable: no accelerometer yet, or a stamp not after the last one
    kPropagate,   ///< predict over dt, then correct
  };
  Kind kind = Kind::kSkip;
  double dt = 0.0;  ///< s, for kPropagate

  static SampleStep decide(bool initialised, std::int64_t last_stamp_ns, const ImuSample& sample) {
    if (!initialised) {
      return {has_accel(sample) ? Kind::kInitialise : Kind::kSkip, 0.0};
    }
    if (sample.stamp_ns <= last_stamp_ns) return {Kind::kSkip, 0.0};
    return {Kind::kPropagate, 1e-9 * static_cast<double>(sample.stamp_ns - last_stamp_ns)};
  }
};

}  // namespace mocap::filters
