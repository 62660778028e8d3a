// SPDX-License-Identifier: MIT
#include "csv_table.hpp"

#include <cctype>
#include <charconv>
#include <limits>

#include "mocap/clients/trial_csv.hpp"

namespace mocap::clients {

namespace {

/// A longer line is not a CSV row of an IMU (and would only grow memory).
constexpr std::size_t kMaxLineBytes = 1 << 20;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

bool is_comment(std::string_view line) {
  line = trim(line);
  return line.starts_with('#') || line.starts_with("//");
}

HeaderCell header_cell(const std::string& text) {
  HeaderCell cell;
  cell.text = std::string(trim(text));
  std::string_view name = cell.text;
  if (!name.empty() && (name.back() == ')' || name.back() == ']')) {
    const char open = name.back() == ')' ? '(' : '[';
    if (const auto at = name.rfind(open); at != std::string_view::npos) {
      cell.unit = std::string(trim(name.substr(at + 1, name.size() - at - 2)));
      name = name.substr(0, at);
    }
  }
  for (const unsigned char c : name) {
    if (std::isalnum(c)) cell.name += static_cast<char>(std::tolower(c));
  }
  return cell;
}

}  // namespace

std::string shown(std::string_view text) {
  std::string out;
  for (const unsigned char c : text.substr(0, 40)) out += c < 0x20 || c == 0x7f ? '?' : static_cast<char>(c);
  if (text.size() > 40) out += "...";
  return out;
}

CsvTable::CsvTable(std::istream& in, std::string source) : in_(in), source_(std::move(source)) {
  do {
    if (!read_line()) fail(line_ + 1, "empty file: expected a header line");
    if (line_ == 1 && text_.starts_with("\xEF\xBB\xBF")) text_.erase(0, 3);  // a UTF-8 byte order mark
  } while (trim(text_).empty() || is_comment(text_));
  header_line_ = line_;
  for (const char d : {',', '\t', ';'}) {
    if (text_.find(d) != std::string::npos) {
      delimiter_ = d;
      break;
    }
  }
  split(text_);
  for (const auto& f : fields_) header_.push_back(header_cell(f));
}

bool CsvTable::read_line() {
  text_.clear();
  if (!std::getline(in_, text_)) return false;
  ++line_;
  if (text_.size() > kMaxLineBytes)
    fail(line_, "line longer than " + std::to_string(kMaxLineBytes) + " bytes");
  if (!text_.empty() && text_.back() == '\r') text_.pop_back();
  return true;
}

void CsvTable::split(std::string_view line) {
  fields_.clear();
  fields_.emplace_back();
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c != '"') {
        fields_.back() += c;
      } else if (i + 1 < line.size() && line[i + 1] == '"') {
        fields_.back() += '"';
        ++i;
      } else {
        quoted = false;
      }
    } else if (c == '"' && trim(fields_.back()).empty()) {
      fields_.back().clear();
      quoted = true;
    } else if (c == delimiter_) {
      fields_.emplace_back();
    } else {
      fields_.back() += c;
    }
  }
  if (quoted) fail(line_, "a quoted field is not closed on its line");
}

bool CsvTable::next() {
  while (read_line()) {
    if (trim(text_).empty()) continue;
    split(text_);
    if (fields_.size() != header_.size()) {
      fail(line_, "has " + std::to_string(fields_.size()) + " fields, expected " +
                      std::to_string(header_.size()) + " (as the header)");
    }
    return true;
  }
  return false;
}

double CsvTable::number(std::size_t column, bool empty_is_nan) const {
  std::string_view field = trim(fields_[column]);
  if (field == "nan" || field == "NaN" || field == "NAN" || (empty_is_nan && field.empty())) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  std::string decimal;
  if (delimiter_ == ';' && field.find(',') != std::string_view::npos) {
    decimal = std::string(field);
    for (char& c : decimal) c = c == ',' ? '.' : c;
    field = decimal;
  }
  // from_chars reads what strtod reads, except a leading '+'.
  const std::string_view digits = field.starts_with('+') ? field.substr(1) : field;
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  if (digits.empty() || (digits.starts_with('-') && field.starts_with('+')) || ec != std::errc() ||
      ptr != digits.data() + digits.size()) {
    fail_column(line_, column, "'" + shown(fields_[column]) + "' is not a number");
  }
  return v;
}

void CsvTable::fail(std::size_t line, const std::string& message) const {
  throw CsvError(source_ + ":" + std::to_string(line) + ": " + message);
}

void CsvTable::fail_column(std::size_t line, std::size_t column, const std::string& message) const {
  fail(line, "column " + shown(header_[column].text) + ": " + message);
}

}  // namespace mocap::clients
