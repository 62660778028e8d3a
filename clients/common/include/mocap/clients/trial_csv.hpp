// SPDX-License-Identifier: MIT
// Trials and recordings as CSV, read by column name (docs/recording.md, "Importing recordings"):
// - one IMU per file; a header line names the columns, unknown ones are ignored;
// - the BROAD layout (../shared/data/broad/README.md) t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z
//   [,opt_qw,opt_qx,opt_qy,opt_qz,movement] and other common spellings (time/timestamp, gyro_x/gx,
//   accel_x/ax, mag_x/mx, "Gyroscope x (rad/s)", ...), separated by commas, tabs or semicolons;
// - units stated in a header ("gyr_x (deg/s)", "timestamp_ns"), otherwise the TrialUnits given (by
//   default the BROAD units: s, rad/s, m/s²; the magnetometer in any unit);
// and the estimate layout t,qw,qx,qy,qz (sensor→ENU). Used by replay, record, eval and the tests.
#pragma once

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "mocap/filters/conventions.hpp"
#include "mocap/filters/imu_sample.hpp"

namespace mocap::clients {

/// A malformed file: what() is "FILE:LINE: message", or "FILE:LINE: column NAME: message" when one column
/// is to blame (LINE counts from 1, the header is the first line that is not blank or a comment).
class CsvError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Seconds since the first sample → integer nanoseconds, the same way on every path (eval, replay), so
/// that the daemon and the offline evaluator run the same arithmetic.
std::int64_t seconds_to_stamp_ns(double t);

enum class TimeUnit { kS, kMs, kUs, kNs };
enum class GyroUnit { kRadPerS, kDegPerS };
enum class AccelUnit { kMPerS2, kG };  ///< g = 9.80665 m/s²

/// Units of the columns whose header does not state its own; unset = the BROAD unit (s, rad/s, m/s²). The
/// magnetometer is read as it is in any unit (µT or arbitrary): the filters use its direction and relative
/// norm only.
struct TrialUnits {
  std::optional<TimeUnit> time;
  std::optional<GyroUnit> gyro;
  std::optional<AccelUnit> accel;
};

/// `--units` text: unit names separated by commas, at most one per quantity: s|ms|us|ns, rad/s|deg/s,
/// m/s2|g, uT|au. Throws std::invalid_argument saying what is wrong.
TrialUnits parse_trial_units(std::string_view text);

struct TrialRow {
  double t = 0.0;             ///< s, as written in the file (converted from ms, us or ns)
  filters::ImuSample sample;  ///< stamp_ns from t (seconds_to_stamp_ns); mag NaN where absent
  filters::Quat truth_StoE;   ///< optical ground truth, NaN where occluded or absent
  bool movement = false;      ///< part of the movement phase used by the BROAD metrics
};

struct Trial {
  std::string name;        ///< file stem, e.g. 02_undisturbed_slow_rotation_B
  bool has_truth = false;  ///< the file has the opt_q* and movement columns
  std::vector<TrialRow> rows;
};

/// Reads a trial or recording. Throws CsvError naming the file, line and column of the first problem.
Trial read_trial_csv(const std::filesystem::path& path, const TrialUnits& units = {});
/// The same from a stream; `source` names it in errors and gives the trial its name.
Trial read_trial_csv(std::istream& in, const std::string& source, const TrialUnits& units = {});

/// One row of an orientation estimate.
struct OrientationRow {
  double t = 0.0;
  filters::Quat q_StoE;
};

/// The estimate layout's header line, with its newline.
std::string orientation_csv_header();
/// One row of it, with its newline: shortest round-trip number text, so a re-read gives the same doubles.
std::string orientation_csv_row(const OrientationRow& row);
/// Writes `t,qw,qx,qy,qz` (orientation_csv_header and _row).
void write_orientation_csv(const std::filesystem::path& path, std::span<const OrientationRow> rows);
/// Reads a file with columns t,qw,qx,qy,qz (others ignored). Throws CsvError naming the file and line.
std::vector<OrientationRow> read_orientation_csv(const std::filesystem::path& path);

}  // namespace mocap::clients
