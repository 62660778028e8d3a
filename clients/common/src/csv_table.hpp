// SPDX-License-Identifier: MIT
// The text side of the CSV readers: comment and blank lines, the header, fields split on the file's
// delimiter (comma, tab or semicolon, from the header) with double-quoted fields, numbers, and errors that
// name the file, line and column. What the columns mean is trial_csv.cpp's business.
#pragma once

#include <cstddef>
#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mocap::clients {

/// One header cell: `Gyroscope x (rad/s)` → name "gyroscopex", unit "rad/s".
struct HeaderCell {
  std::string text;  ///< as written (unquoted, trimmed)
  std::string name;  ///< lower-case letters and digits only: how columns are matched
  std::string unit;  ///< what a trailing "(...)" or "[...]" said, trimmed; empty if none
};

class CsvTable {
 public:
  /// Reads up to the header. Throws CsvError for an empty file or a malformed header.
  CsvTable(std::istream& in, std::string source);

  [[nodiscard]] const std::vector<HeaderCell>& header() const { return header_; }
  /// Reads the next data row (blank lines skipped), checking its field count; false at the end.
  bool next();
  [[nodiscard]] const std::vector<std::string>& fields() const { return fields_; }
  [[nodiscard]] std::size_t line() const { return line_; }
  /// The header's line (after any blank and comment lines).
  [[nodiscard]] std::size_t header_line() const { return header_line_; }

  /// The number in field `column` of the current row: NaN for nan/NaN (and, if `empty_is_nan`, for an
  /// empty field), else a decimal number (with ',' as the decimal mark in a ';'-separated file).
  [[nodiscard]] double number(std::size_t column, bool empty_is_nan) const;

  [[noreturn]] void fail(std::size_t line, const std::string& message) const;
  [[noreturn]] void fail_column(std::size_t line, std::size_t column, const std::string& message) const;

 private:
  bool read_line();
  void split(std::string_view line);

  std::istream& in_;
  std::string source_;
  char delimiter_ = ',';
  std::size_t line_ = 0;
  std::size_t header_line_ = 0;
  std::string text_;
  std::vector<HeaderCell> header_;
  std::vector<std::string> fields_;
};

/// At most 40 bytes of `text` for an error message, control characters shown as '?', so a hostile file
/// cannot break the one-line message.
[[nodiscard]] std::string shown(std::string_view text);

}  // namespace mocap::clients
