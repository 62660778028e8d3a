// SPDX-License-Identifier: MIT
#include "mocap/clients/trial_csv.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>

#include "csv_table.hpp"
#include "mocap/filters/conventions.hpp"

namespace mocap::clients {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// int64 nanoseconds reach ±9.22e9 s.
constexpr double kMaxAbsSeconds = 9.2e9;

/// What a column holds.
enum Quantity : std::size_t {
  kTime,
  kGyroX,
  kGyroY,
  kGyroZ,
  kAccelX,
  kAccelY,
  kAccelZ,
  kMagX,
  kMagY,
  kMagZ,
  kTruthW,
  kTruthX,
  kTruthY,
  kTruthZ,
  kMovement,
  kQuantities
};

constexpr std::array<std::string_view, kQuantities> kCanonical{
    "t",     "gyr_x", "gyr_y",  "gyr_z",  "acc_x",  "acc_y",  "acc_z",   "mag_x",
    "mag_y", "mag_z", "opt_qw", "opt_qx", "opt_qy", "opt_qz", "movement"};

/// Header names (HeaderCell::name: lower-case letters and digits) and what they hold; an axis letter is
/// appended to the vector ones.
struct Alias {
  std::string_view name;
  Quantity first;  ///< the x quantity of a vector, or the quantity itself
  bool vector;
};
constexpr std::array<Alias, 22> kAliases{{
    {"t", kTime, false},
    {"time", kTime, false},
    {"timestamp", kTime, false},
    {"times", kTime, false},
    {"seconds", kTime, false},
    {"secondselapsed", kTime, false},
    {"gyr", kGyroX, true},
    {"gyro", kGyroX, true},
    {"gyroscope", kGyroX, true},
    {"g", kGyroX, true},
    {"angularvelocity", kGyroX, true},
    {"acc", kAccelX, true},
    {"accel", kAccelX, true},
    {"accelerometer", kAccelX, true},
    {"acceleration", kAccelX, true},
    {"a", kAccelX, true},
    {"mag", kMagX, true},
    {"magnetometer", kMagX, true},
    {"magneticfield", kMagX, true},
    {"m", kMagX, true},
    {"optq", kTruthW, true},
    {"movement", kMovement, false},
}};

/// Time columns whose name says the unit: timestamp_ns, time_ms, t_us, ...
std::optional<TimeUnit> time_suffix(std::string_view& name) {
  static constexpr std::array<std::pair<std::string_view, TimeUnit>, 3> kSuffixes{
      {{"ns", TimeUnit::kNs}, {"us", TimeUnit::kUs}, {"ms", TimeUnit::kMs}}};
  for (const auto& [suffix, unit] : kSuffixes) {
    if (name.size() > 2 && name.ends_with(suffix)) {
      name.remove_suffix(2);
      return unit;
    }
  }
  return std::nullopt;
}

/// What a header name holds, and the spelling (alias) that said so.
struct Reading {
  Quantity quantity;
  const Alias* alias;
};

std::optional<Reading> quantity_of(std::string_view name, std::optional<TimeUnit>& time_unit) {
  std::string_view base = name;
  time_unit = time_suffix(base);
  for (const auto& alias : kAliases) {
    if (alias.first == kTime && base == alias.name) return Reading{kTime, &alias};
  }
  time_unit.reset();
  for (const auto& alias : kAliases) {
    if (alias.first == kTime) continue;
    if (!alias.vector) {
      if (name == alias.name) return Reading{alias.first, &alias};
      continue;
    }
    if (name.size() != alias.name.size() + 1 || !name.starts_with(alias.name)) continue;
    const char axis = name.back();
    if (alias.first == kTruthW) {
      if (axis == 'w') return Reading{kTruthW, &alias};
      if (axis >= 'x' && axis <= 'z') return Reading{static_cast<Quantity>(kTruthX + (axis - 'x')), &alias};
    } else if (axis >= 'x' && axis <= 'z') {
      return Reading{static_cast<Quantity>(alias.first + static_cast<std::size_t>(axis - 'x')), &alias};
    }
  }
  return std::nullopt;
}

/// A unit's text normalised: "m/s^2", "m/s²" → "m/s2"; "°/s" → "deg/s"; "µT" → "ut".
std::string normalised_unit(std::string_view text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == ' ' || c == '^' || c == '.') continue;
    if (text.substr(i).starts_with("\xC2\xB2")) {  // ²
      out += '2';
      ++i;
    } else if (text.substr(i).starts_with("\xC2\xB0")) {  // °
      out += "deg";
      ++i;
    } else if (text.substr(i).starts_with("\xC2\xB5") || text.substr(i).starts_with("\xCE\xBC")) {  // µ, μ
      out += 'u';
      ++i;
    } else {
      out += static_cast<char>(std::tolower(c));
    }
  }
  return out;
}

struct UnitName {
  std::string_view text;
  enum Kind { kTimeKind, kGyroKind, kAccelKind, kMagKind } kind;
  int value;
};
constexpr std::array<UnitName, 15> kUnitNames{{
    {"s", UnitName::kTimeKind, static_cast<int>(TimeUnit::kS)},
    {"ms", UnitName::kTimeKind, static_cast<int>(TimeUnit::kMs)},
    {"us", UnitName::kTimeKind, static_cast<int>(TimeUnit::kUs)},
    {"ns", UnitName::kTimeKind, static_cast<int>(TimeUnit::kNs)},
    {"rad/s", UnitName::kGyroKind, static_cast<int>(GyroUnit::kRadPerS)},
    {"deg/s", UnitName::kGyroKind, static_cast<int>(GyroUnit::kDegPerS)},
    {"dps", UnitName::kGyroKind, static_cast<int>(GyroUnit::kDegPerS)},
    {"m/s2", UnitName::kAccelKind, static_cast<int>(AccelUnit::kMPerS2)},
    {"ms-2", UnitName::kAccelKind, static_cast<int>(AccelUnit::kMPerS2)},
    {"g", UnitName::kAccelKind, static_cast<int>(AccelUnit::kG)},
    {"ut", UnitName::kMagKind, 0},
    {"au", UnitName::kMagKind, 0},
    {"arbitrary", UnitName::kMagKind, 0},
    {"gauss", UnitName::kMagKind, 0},
    {"mg", UnitName::kMagKind, 0},
}};

std::optional<UnitName> unit_named(std::string_view text) {
  const std::string n = normalised_unit(text);
  for (const auto& u : kUnitNames) {
    if (u.text == n) return u;
  }
  return std::nullopt;
}

/// How the file's columns map onto a trial, and the factors that bring them to the trial's units.
struct Layout {
  std::array<std::optional<std::size_t>, kQuantities> column;
  TimeUnit time = TimeUnit::kS;
  GyroUnit gyro = GyroUnit::kRadPerS;
  AccelUnit accel = AccelUnit::kMPerS2;
};

/// The unit a header states for `column` of kind `kind`, checked against what --units said.
template <class Unit>
void take_unit(const CsvTable& table, std::size_t column, UnitName::Kind kind, std::optional<Unit> given,
               std::optional<Unit> from_name, Unit& out, const char* names) {
  std::optional<Unit> stated = from_name;
  if (const auto& text = table.header()[column].unit; !text.empty()) {
    const auto u = unit_named(text);
    if (!u || u->kind != kind) {
      table.fail_column(table.header_line(), column, "unit '" + shown(text) + "' is not one of " + names);
    }
    stated = static_cast<Unit>(u->value);
  }
  if (stated && given && *stated != *given) {
    table.fail_column(table.header_line(), column, "its header states another unit than --units");
  }
  out = stated.value_or(given.value_or(out));
}

Layout layout_of(const CsvTable& table, const TrialUnits& units) {
  Layout layout;
  std::optional<TimeUnit> time_from_name;
  // The axes of one vector share a spelling: "gyro_x,gyr_y,gyr_z" is a typo more likely than a layout.
  std::map<Quantity, std::size_t> vector_spelled_by;  // first quantity of a vector → its first column
  for (std::size_t i = 0; i < table.header().size(); ++i) {
    std::optional<TimeUnit> unit;
    const auto reading = quantity_of(table.header()[i].name, unit);
    if (!reading) continue;  // a column this reader does not use
    const Quantity q = reading->quantity;
    if (q == kTime && layout.column[kTime]) continue;  // the first time column is the time
    if (layout.column[q]) {
      table.fail_column(table.header_line(), i,
                        "holds " + std::string(kCanonical[q]) + " like column " +
                            shown(table.header()[*layout.column[q]].text));
    }
    if (reading->alias->vector) {
      const auto [first, added] = vector_spelled_by.emplace(reading->alias->first, i);
      std::optional<TimeUnit> ignored;
      if (!added && quantity_of(table.header()[first->second].name, ignored)->alias != reading->alias) {
        table.fail_column(table.header_line(), i,
                          "is spelled unlike column " + shown(table.header()[first->second].text) +
                              " of the same vector: write its three axes alike");
      }
    }
    layout.column[q] = i;
    if (q == kTime) time_from_name = unit;
  }
  const auto require = [&](std::initializer_list<Quantity> all, bool optional) {
    std::size_t present = 0;
    for (const Quantity q : all) present += layout.column[q] ? 1 : 0;
    if (present == all.size() || (optional && present == 0)) return;
    for (const Quantity q : all) {
      if (!layout.column[q]) {
        table.fail(table.header_line(),
                   "no " + std::string(kCanonical[q]) + " column (the names read are in docs/recording.md)");
      }
    }
  };
  require({kTime}, false);
  require({kGyroX, kGyroY, kGyroZ}, false);
  require({kAccelX, kAccelY, kAccelZ}, false);
  require({kMagX, kMagY, kMagZ}, true);
  require({kTruthW, kTruthX, kTruthY, kTruthZ, kMovement}, true);
  take_unit(table, *layout.column[kTime], UnitName::kTimeKind, units.time, time_from_name, layout.time,
            "s, ms, us, ns");
  for (const Quantity q : {kGyroX, kGyroY, kGyroZ}) {
    take_unit<GyroUnit>(table, *layout.column[q], UnitName::kGyroKind, units.gyro, std::nullopt, layout.gyro,
                        "rad/s, deg/s");
  }
  for (const Quantity q : {kAccelX, kAccelY, kAccelZ}) {
    take_unit<AccelUnit>(table, *layout.column[q], UnitName::kAccelKind, units.accel, std::nullopt,
                         layout.accel, "m/s2, g");
  }
  return layout;
}

double seconds_per(TimeUnit u) {
  switch (u) {
    case TimeUnit::kMs:
      return 1e-3;
    case TimeUnit::kUs:
      return 1e-6;
    case TimeUnit::kNs:
      return 1e-9;
    case TimeUnit::kS:
      break;
  }
  return 1.0;
}

std::string format_number(double v) {
  if (std::isnan(v)) return "nan";
  std::array<char, 32> buf{};
  const auto result = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), result.ptr);
}

}  // namespace

std::int64_t seconds_to_stamp_ns(double t) { return std::llround(t * 1e9); }

TrialUnits parse_trial_units(std::string_view text) {
  TrialUnits units;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string_view item = text.substr(start, comma - start);
    start = comma + 1;
    const auto u = unit_named(item);
    if (!u) {
      throw std::invalid_argument("'" + shown(item) +
                                  "' is not a unit: use s|ms|us|ns, rad/s|deg/s, m/s2|g, uT|au");
    }
    const auto set = [&](auto& field, auto value) {
      if (field) throw std::invalid_argument("two units for one quantity ('" + shown(item) + "')");
      field = value;
    };
    switch (u->kind) {
      case UnitName::kTimeKind:
        set(units.time, static_cast<TimeUnit>(u->value));
        break;
      case UnitName::kGyroKind:
        set(units.gyro, static_cast<GyroUnit>(u->value));
        break;
      case UnitName::kAccelKind:
        set(units.accel, static_cast<AccelUnit>(u->value));
        break;
      case UnitName::kMagKind:
        break;  // read as it is
    }
  }
  return units;
}

Trial read_trial_csv(std::istream& in, const std::string& source, const TrialUnits& units) {
  CsvTable table(in, source);
  const Layout layout = layout_of(table, units);
  Trial trial;
  trial.name = std::filesystem::path(source).stem().string();
  trial.has_truth = layout.column[kTruthW].has_value();
  const double gyro_factor = layout.gyro == GyroUnit::kDegPerS ? std::numbers::pi / 180.0 : 1.0;
  const double accel_factor = layout.accel == AccelUnit::kG ? filters::kStandardGravity : 1.0;
  const auto value = [&](Quantity q, bool empty_is_nan) {
    return table.number(*layout.column[q], empty_is_nan);
  };
  const auto vector = [&](Quantity x, double factor, bool empty_is_nan) -> Eigen::Vector3d {
    return Eigen::Vector3d(value(x, empty_is_nan), value(static_cast<Quantity>(x + 1), empty_is_nan),
                           value(static_cast<Quantity>(x + 2), empty_is_nan)) *
           factor;
  };
  while (table.next()) {
    TrialRow row;
    const double time = value(kTime, false);
    if (!std::isfinite(time) || !(std::abs(time * seconds_per(layout.time)) < kMaxAbsSeconds)) {
      table.fail_column(table.line(), *layout.column[kTime],
                        "the time must be a finite number of at most 9.2e9 s");
    }
    if (layout.time == TimeUnit::kS) {
      row.t = time;
      row.sample.stamp_ns = seconds_to_stamp_ns(time);
    } else {
      row.sample.stamp_ns = std::llround(time * (seconds_per(layout.time) * 1e9));
      row.t = static_cast<double>(row.sample.stamp_ns) * 1e-9;
    }
    // A unit factor of 1 leaves every value exact: BROAD's files, already in these units, read bit for bit.
    row.sample.gyr_S = vector(kGyroX, gyro_factor, false);
    row.sample.acc_S = vector(kAccelX, accel_factor, false);
    row.sample.mag_S = layout.column[kMagX] ? vector(kMagX, 1.0, true) : Eigen::Vector3d::Constant(kNaN);
    if (trial.has_truth) {
      row.truth_StoE = {value(kTruthW, true), value(kTruthX, true), value(kTruthY, true),
                        value(kTruthZ, true)};
      row.movement = value(kMovement, true) == 1.0;
    } else {
      row.truth_StoE.setConstant(kNaN);
    }
    trial.rows.push_back(row);
  }
  return trial;
}

Trial read_trial_csv(const std::filesystem::path& path, const TrialUnits& units) {
  std::ifstream in(path);
  if (!in) throw CsvError(path.string() + ": cannot open file");
  return read_trial_csv(in, path.string(), units);
}

std::string orientation_csv_header() { return "t,qw,qx,qy,qz\n"; }

std::string orientation_csv_row(const OrientationRow& r) {
  return format_number(r.t) + ',' + format_number(r.q_StoE(0)) + ',' + format_number(r.q_StoE(1)) + ',' +
         format_number(r.q_StoE(2)) + ',' + format_number(r.q_StoE(3)) + '\n';
}

void write_orientation_csv(const std::filesystem::path& path, std::span<const OrientationRow> rows) {
  std::ofstream out(path);
  if (!out) throw CsvError(path.string() + ": cannot create file");
  out << orientation_csv_header();
  for (const auto& r : rows) out << orientation_csv_row(r);
  if (!out) throw CsvError(path.string() + ": write failed");
}

std::vector<OrientationRow> read_orientation_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw CsvError(path.string() + ": cannot open file");
  CsvTable table(in, path.string());
  constexpr std::array<std::string_view, 5> kNames{"t", "qw", "qx", "qy", "qz"};
  std::array<std::size_t, 5> column{};
  for (std::size_t k = 0; k < kNames.size(); ++k) {
    std::size_t i = 0;
    while (i < table.header().size() && table.header()[i].name != kNames[k]) ++i;
    if (i == table.header().size()) table.fail(table.header_line(), "no column " + std::string(kNames[k]));
    column[k] = i;
  }
  std::vector<OrientationRow> rows;
  while (table.next()) {
    const double t = table.number(column[0], false);
    if (!std::isfinite(t)) table.fail_column(table.line(), column[0], "must be a finite number");
    rows.push_back({t, filters::Quat(table.number(column[1], false), table.number(column[2], false),
                                     table.number(column[3], false), table.number(column[4], false))});
  }
  return rows;
}

}  // namespace mocap::clients
