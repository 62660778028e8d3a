// SPDX-License-Identifier: MIT
// The one YAML reader of mocapd's files (the configuration and the calibration file). It parses one
// bounded document, then reads typed and range-checked values out of it, collecting every mistake as
// FILE:LINE: KEY: message. Nothing it does throws but throw_errors(): a hostile file is an error like
// any other, never a crash, a hang or an exhausted memory.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "config/bounded_file.hpp"
#include "mocap/server/config.hpp"

namespace mocap::server {

/// Errors kept; one more error says that the rest were left out.
inline constexpr std::size_t kYamlMaxErrors = 100;

/// The bounds of a real number; a number outside them, infinite or NaN is an error that names them.
struct Range {
  double min;
  double max;
  bool min_open = false;  ///< the number must be above min, not equal to it
  /// [min, max]
  static constexpr Range closed(double min, double max) { return {min, max}; }
  /// (min, max]: for quantities that must be positive.
  static constexpr Range above(double min, double max) { return {min, max, true}; }
  /// Any finite number.
  static constexpr Range finite() {
    return {std::numeric_limits<double>::lowest(), std::numeric_limits<double>::max()};
  }
  [[nodiscard]] bool contains(double v) const;
  /// ">= 0.05 and <= 3600", "> 0 and <= 60"
  [[nodiscard]] std::string text() const;
};

/// The bounds of an integer, both included.
struct IntRange {
  long long min;
  long long max;
};

/// A name a value may be spelled as, e.g. {"reliable", Reliability::kReliable}.
template <class E>
using Choice = std::pair<std::string_view, E>;

class YamlReader;

/// A mapping of the document and the dotted path of its keys. Its keys are text and each is there once:
/// the reader reported the others and left them out. Reads take a key; a value that is absent leaves
/// `out` unchanged, and so does a bad one, which is reported at its line as PATH.KEY.
class YamlMap {
 public:
  struct Entry {
    std::string key;
    YAML::Node key_node;
    YAML::Node value;
  };

  /// The dotted path of `key` in this mapping.
  [[nodiscard]] std::string path(std::string_view key) const;
  [[nodiscard]] const YAML::Node& node() const { return node_; }
  /// The entries in file order.
  [[nodiscard]] const std::vector<Entry>& entries() const { return entries_; }
  /// The value of `key`, nullptr when absent.
  [[nodiscard]] const YAML::Node* find(std::string_view key) const;

  /// Reports "missing" for each of `keys` that is absent; true when none is.
  bool require(std::initializer_list<const char*> keys) const;
  /// An error at the value of `key` (this mapping's line when absent), keyed PATH.KEY.
  void error(std::string_view key, const std::string& message) const;

  // Each returns true when it set `out`.
  bool read(std::string_view key, std::string& out) const;
  /// A name that goes on the wire (YamlReader::name).
  bool read_name(std::string_view key, std::string& out) const;
  bool read(std::string_view key, bool& out) const;
  bool read(std::string_view key, double& out, Range range) const;
  bool read(std::string_view key, int& out, IntRange range) const;
  template <class E>
  bool read(std::string_view key, E& out, std::type_identity_t<std::span<const Choice<E>>> choices) const;
  bool read_ipv4(std::string_view key, std::string& out) const;
  /// A list of IPv4 addresses; any bad item leaves `out` unchanged.
  bool read_ipv4_list(std::string_view key, std::vector<std::string>& out) const;

  /// The mapping under `key`; nullopt when absent or not a mapping (reported). With `known`, every other
  /// key is reported as unknown.
  [[nodiscard]] std::optional<YamlMap> map(std::string_view key) const;
  [[nodiscard]] std::optional<YamlMap> map(std::string_view key,
                                           std::initializer_list<const char*> known) const;
  [[nodiscard]] std::optional<YamlMap> map(std::string_view key, const std::vector<std::string>& known) const;

 private:
  friend class YamlReader;
  YamlMap(YamlReader& reader, YAML::Node node, std::string path, std::vector<Entry> entries)
      : reader_(&reader), node_(std::move(node)), path_(std::move(path)), entries_(std::move(entries)) {}

  /// Reads `key` with `read(node, path)` -> optional, into `out`.
  template <class T, class Read>
  bool read_with(std::string_view key, T& out, Read read) const;

  YamlReader* reader_;
  YAML::Node node_;
  std::string path_;
  std::vector<Entry> entries_;
};

/// One parsed document and the errors found in it so far.
class YamlReader {
 public:
  /// Parses `text`, named `source` in errors. Too big, not UTF-8, control characters, several
  /// documents, nested deeper than kYamlMaxDepth, more than kYamlMaxNodes nodes (aliases expanded), a
  /// recursive alias and bad syntax are errors, and root() is then null.
  YamlReader(std::string_view text, std::string source);
  /// Reads and parses the file at `path`, named by it in errors; a file that cannot be read, a directory
  /// or a file above kYamlMaxBytes is an error.
  static YamlReader from_file(const std::filesystem::path& path);
  /// The same, but nullopt when there is no file at `path`.
  static std::optional<YamlReader> from_file_if_exists(const std::filesystem::path& path);

  YamlReader(YamlReader&&) = default;
  YamlReader& operator=(YamlReader&&) = default;
  YamlReader(const YamlReader&) = delete;
  YamlReader& operator=(const YamlReader&) = delete;

  [[nodiscard]] const std::string& source() const { return source_; }
  /// The document; null when it is empty or could not be read.
  [[nodiscard]] const YAML::Node& root() const { return root_; }

  /// `node` as a mapping at `path` ("" for the document); nullopt when it is not one (reported).
  /// With `known`, every other key is reported as unknown.
  [[nodiscard]] std::optional<YamlMap> map(const YAML::Node& node, const std::string& path);
  [[nodiscard]] std::optional<YamlMap> map(const YAML::Node& node, const std::string& path,
                                           std::initializer_list<const char*> known);
  [[nodiscard]] std::optional<YamlMap> map(const YAML::Node& node, const std::string& path,
                                           const std::vector<std::string>& known);
  /// The items of a list.
  [[nodiscard]] std::optional<std::vector<YAML::Node>> list(const YAML::Node& node, const std::string& path);

  // Single values; each reports what is wrong at the node's line as `path` and returns nullopt.
  [[nodiscard]] std::optional<std::string> text(const YAML::Node& node, const std::string& path);
  /// Text that names something on the wire (a sensor, segment, actor, server): see names.hpp.
  [[nodiscard]] std::optional<std::string> name(const YAML::Node& node, const std::string& path);
  /// true/false, yes/no, on/off (yaml-cpp's spellings).
  [[nodiscard]] std::optional<bool> boolean(const YAML::Node& node, const std::string& path);
  /// A decimal real, or .inf/.nan spelt the YAML way (then out of every range).
  [[nodiscard]] std::optional<double> number(const YAML::Node& node, const std::string& path, Range range);
  /// A decimal integer.
  [[nodiscard]] std::optional<int> integer(const YAML::Node& node, const std::string& path, IntRange range);
  template <class E>
  [[nodiscard]] std::optional<E> choice(const YAML::Node& node, const std::string& path,
                                        std::span<const Choice<E>> choices);
  /// A dotted quad, each part 0..255.
  [[nodiscard]] std::optional<std::string> ipv4(const YAML::Node& node, const std::string& path);
  [[nodiscard]] std::optional<std::vector<std::string>> ipv4_list(const YAML::Node& node,
                                                                  const std::string& path);
  /// [x, y, z], every number in `range`.
  [[nodiscard]] std::optional<Eigen::Vector3d> vector3(const YAML::Node& node, const std::string& path,
                                                       Range range);
  /// [w, x, y, z], every number in `range`.
  [[nodiscard]] std::optional<Eigen::Vector4d> vector4(const YAML::Node& node, const std::string& path,
                                                       Range range);

  /// Records an error at `node`'s line (0 when it has none); past kYamlMaxErrors, records that more were
  /// left out, once.
  void error(const YAML::Node& node, const std::string& key, const std::string& message);
  /// Records an error at a 1-based line.
  void error_at_line(int line, const std::string& key, const std::string& message);
  /// Records an error found elsewhere (an included file's), as it is.
  void add_error(ConfigError error);
  [[nodiscard]] bool has_errors() const { return !errors_.empty(); }
  [[nodiscard]] const std::vector<ConfigError>& errors() const { return errors_; }
  /// Throws ConfigErrors with every error recorded, if there is any.
  void throw_errors();

 private:
  /// A reader of nothing yet, for read_file.
  explicit YamlReader(std::string source) : source_(std::move(source)) {}
  /// from_file, and with `missing_is_none` from_file_if_exists.
  static std::optional<YamlReader> read_file(const std::filesystem::path& path, bool missing_is_none);
  void parse(std::string_view text);
  template <int N>
  std::optional<Eigen::Matrix<double, N, 1>> vector(const YAML::Node& node, const std::string& path,
                                                    Range range, const char* shape);
  /// The node as one value; otherwise reports "expected `what`, not a list" and returns false.
  bool expect_scalar(const YAML::Node& node, const std::string& path, const char* what);
  void report_bad_choice(const YAML::Node& node, const std::string& path, const std::string& names);

  std::string source_;
  YAML::Node root_;
  std::vector<ConfigError> errors_;
  bool errors_dropped_ = false;
};

/// `text` for an error message: quoted, control characters escaped, at most 60 bytes of it.
std::string quote_for_error(std::string_view text);

/// Call in a catch (...) around a loader: rethrows ConfigErrors as they are and any other exception (a
/// bug, bad_alloc) as a ConfigErrors naming `source`, so that nothing else ever leaves a loader.
[[noreturn]] void rethrow_as_config_errors(const std::string& source);

/// What `read(reader)` makes of the document `open()` returns (nullopt when that is nullopt), or
/// ConfigErrors with every error recorded; nothing else leaves it (rethrow_as_config_errors).
template <class Open, class Read>
auto read_document(const std::string& source, Open open, Read read)
    -> std::optional<decltype(read(std::declval<YamlReader&>()))> {
  try {
    std::optional<YamlReader> reader = open();
    if (!reader) return std::nullopt;
    auto result = read(*reader);
    reader->throw_errors();
    return result;
  } catch (...) {
    rethrow_as_config_errors(source);
  }
}

template <class E>
std::optional<E> YamlReader::choice(const YAML::Node& node, const std::string& path,
                                    std::span<const Choice<E>> choices) {
  const auto name = text(node, path);
  if (!name) return std::nullopt;
  std::string names;
  for (const auto& [spelling, value] : choices) {
    if (spelling == *name) return value;
    names += (names.empty() ? "" : ", ") + std::string(spelling);
  }
  report_bad_choice(node, path, names);
  return std::nullopt;
}

template <class T, class Read>
bool YamlMap::read_with(std::string_view key, T& out, Read read) const {
  const YAML::Node* value = find(key);
  if (value == nullptr) return false;
  auto v = read(*value, path(key));
  if (!v) return false;
  out = std::move(*v);
  return true;
}

template <class E>
bool YamlMap::read(std::string_view key, E& out,
                   std::type_identity_t<std::span<const Choice<E>>> choices) const {
  return read_with(key, out,
                   [&](const YAML::Node& n, const std::string& p) { return reader_->choice(n, p, choices); });
}

}  // namespace mocap::server
