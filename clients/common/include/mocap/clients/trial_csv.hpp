// SPDX-License-Identifier: MIT
// The one CSV layout for recordings and BROAD trials (../shared/data/broad/README.md):
//   t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z[,opt_qw,opt_qx,opt_qy,opt_qz,movement]
// and the estimate layout t,qw,qx,qy,qz (sensor→ENU). Used by replay, record, eval and the tests.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "mocap/filters/conventions.hpp"
#include "mocap/filters/imu_sample.hpp"

namespace mocap::clients {

/// A malformed file: what() is "FILE:LINE: message" (LINE counts from 1, the header is line 1).
class CsvError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Seconds since the first sample → integer nanoseconds, the same way on every path (eval, replay), so
/// that the daemon and the offline evaluator run the same arithmetic.
std::int64_t seconds_to_stamp_ns(double t);

struct TrialRow {
  double t = 0.0;             ///< s, as written in the file
  filters::ImuSample sample;  ///< stamp_ns = seconds_to_stamp_ns(t); mag NaN where absent
  filters::Quat truth_StoE;   ///< optical ground truth, NaN where occluded or absent
  bool movement = false;      ///< part of the movement phase used by the BROAD metrics
};

struct Trial {
  std::string name;        ///< file stem, e.g. 02_undisturbed_slow_rotation_B
  bool has_truth = false;  ///< the file has the opt_q* and movement columns
  std::vector<TrialRow> rows;
};

/// Reads a trial or recording. Throws CsvError naming the file and line of the first problem.
Trial read_trial_csv(const std::filesystem::path& path);

/// One row of an orientation estimate.
struct OrientationRow {
  double t = 0.0;
  filters::Quat q_StoE;
};

/// Writes `t,qw,qx,qy,qz` with shortest round-trip number text, so a re-read gives the same doubles.
void write_orientation_csv(const std::filesystem::path& path, std::span<const OrientationRow> rows);
/// Reads a file written by write_orientation_csv. Throws CsvError naming the file and line.
std::vector<OrientationRow> read_orientation_csv(const std::filesystem::path& path);

}  // namespace mocap::clients
