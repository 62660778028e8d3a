// SPDX-License-Identifier: MIT
#include "mocap/clients/trial_csv.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <string_view>

namespace mocap::clients {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::array<std::string_view, 10> kImuColumns{"t",     "gyr_x", "gyr_y", "gyr_z", "acc_x",
                                                       "acc_y", "acc_z", "mag_x", "mag_y", "mag_z"};
constexpr std::array<std::string_view, 5> kTruthColumns{"opt_qw", "opt_qx", "opt_qy", "opt_qz", "movement"};
constexpr std::array<std::string_view, 5> kOrientationColumns{"t", "qw", "qx", "qy", "qz"};

[[noreturn]] void fail(const std::filesystem::path& path, std::size_t line, const std::string& message) {
  throw CsvError(path.string() + ":" + std::to_string(line) + ": " + message);
}

std::vector<std::string_view> split(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    out.push_back(
        line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) return out;
    start = comma + 1;
  }
}

std::optional<double> parse_number(std::string_view field) {
  while (!field.empty() && field.front() == ' ') field.remove_prefix(1);
  while (!field.empty() && field.back() == ' ') field.remove_suffix(1);
  if (field == "nan" || field == "NaN" || field == "NAN") return kNaN;
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(field.data(), field.data() + field.size(), v);
  if (ec != std::errc() || ptr != field.data() + field.size() || field.empty()) return std::nullopt;
  return v;
}

/// Reads the header and every data row as numbers, checking names and field counts.
template <class RowFn>
void read_rows(const std::filesystem::path& path, std::span<const std::string_view> required,
               std::span<const std::string_view> optional, bool& has_optional, RowFn&& on_row) {
  std::ifstream in(path);
  if (!in) throw CsvError(path.string() + ": cannot open file");
  std::string line;
  if (!std::getline(in, line)) fail(path, 1, "empty file: expected a header line");
  const auto header = split(line);
  const std::size_t with_optional = required.size() + optional.size();
  if (header.size() != required.size() && header.size() != with_optional) {
    fail(path, 1,
         "header has " + std::to_string(header.size()) + " columns, expected " +
             std::to_string(required.size()) + " or " + std::to_string(with_optional));
  }
  for (std::size_t i = 0; i < header.size(); ++i) {
    const std::string_view want = i < required.size() ? required[i] : optional[i - required.size()];
    if (header[i] != want) {
      fail(path, 1,
           "column " + std::to_string(i + 1) + " is '" + std::string(header[i]) + "', expected '" +
               std::string(want) + "'");
    }
  }
  has_optional = header.size() == with_optional;
  std::vector<double> values(header.size());
  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const auto fields = split(line);
    if (fields.size() != header.size()) {
      fail(path, line_no,
           "has " + std::to_string(fields.size()) + " fields, expected " + std::to_string(header.size()));
    }
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const auto v = parse_number(fields[i]);
      if (!v) {
        fail(path, line_no,
             "column '" + std::string(header[i]) + "': '" + std::string(fields[i]) + "' is not a number");
      }
      values[i] = *v;
    }
    if (!std::isfinite(values[0])) fail(path, line_no, "column 't' must be a finite number");
    on_row(values, line_no);
  }
}

std::string format_number(double v) {
  if (std::isnan(v)) return "nan";
  std::array<char, 32> buf{};
  const auto result = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), result.ptr);
}

}  // namespace

std::int64_t seconds_to_stamp_ns(double t) { return std::llround(t * 1e9); }

Trial read_trial_csv(const std::filesystem::path& path) {
  Trial trial;
  trial.name = path.stem().string();
  read_rows(path, kImuColumns, kTruthColumns, trial.has_truth,
            [&](const std::vector<double>& v, std::size_t) {
              TrialRow row;
              row.t = v[0];
              row.sample.stamp_ns = seconds_to_stamp_ns(v[0]);
              row.sample.gyr_S = {v[1], v[2], v[3]};
              row.sample.acc_S = {v[4], v[5], v[6]};
              row.sample.mag_S = {v[7], v[8], v[9]};
              if (trial.has_truth) {
                row.truth_StoE = {v[10], v[11], v[12], v[13]};
                row.movement = v[14] == 1.0;
              } else {
                row.truth_StoE.setConstant(kNaN);
              }
              trial.rows.push_back(row);
            });
  return trial;
}

void write_orientation_csv(const std::filesystem::path& path, std::span<const OrientationRow> rows) {
  std::ofstream out(path);
  if (!out) throw CsvError(path.string() + ": cannot create file");
  out << "t,qw,qx,qy,qz\n";
  for (const auto& r : rows) {
    out << format_number(r.t) << ',' << format_number(r.q_StoE(0)) << ',' << format_number(r.q_StoE(1)) << ','
        << format_number(r.q_StoE(2)) << ',' << format_number(r.q_StoE(3)) << '\n';
  }
  if (!out) throw CsvError(path.string() + ": write failed");
}

std::vector<OrientationRow> read_orientation_csv(const std::filesystem::path& path) {
  std::vector<OrientationRow> rows;
  bool unused = false;
  read_rows(path, kOrientationColumns, {}, unused, [&](const std::vector<double>& v, std::size_t) {
    rows.push_back({v[0], filters::Quat(v[1], v[2], v[3], v[4])});
  });
  return rows;
}

}  // namespace mocap::clients
