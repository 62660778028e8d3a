// SPDX-License-Identifier: MIT
#include "config/yaml_reader.hpp"

#include <utf8.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <set>
#include <sstream>

#include "config/bounded_file.hpp"
#include "config/scalar_text.hpp"
#include "config/yaml_limits.hpp"
#include "mocap/filters/param_field.hpp"
#include "mocap/text/names.hpp"

namespace mocap::server {

namespace {

std::string join(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

/// 1-based line of `node`, 0 when it has none (a key that is absent).
int line_of(const YAML::Node& node) {
  return node.IsDefined() && node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
}

/// What `node` is, for "expected X, not Y".
std::string kind_of(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Null:
      return "empty (~)";
    case YAML::NodeType::Scalar:
      return "a single value";
    case YAML::NodeType::Undefined:
      break;
  }
  return "missing";
}

bool is_utf8(std::string_view text) { return utf8::is_valid(text.begin(), text.end()); }

/// `text` made safe for a one-line message (names.hpp), cut after 60 bytes.
std::string printable(std::string_view text) { return text::escaped(text, 60); }

/// Why a text value or key of the document is not UTF-8 (it was before parsing).
constexpr const char* kNotUtf8 =
    "is not UTF-8 text (yaml-cpp reads the escapes \\N and \\_ as single bytes: "
    "write the character itself)";

/// The first byte YAML text must not hold: a control character other than tab and line breaks, or one
/// that is not part of UTF-8 (YAML is Unicode; mocapd reads UTF-8 only). Its offset and what is wrong.
std::optional<std::pair<std::size_t, std::string>> find_bad_byte(std::string_view text) {
  const auto hex = [](unsigned char b) {
    char out[5];
    std::snprintf(out, sizeof out, "0x%02x", b);
    return std::string(out);
  };
  const auto invalid = static_cast<std::size_t>(utf8::find_invalid(text.begin(), text.end()) - text.begin());
  for (std::size_t i = 0; i < invalid; ++i) {
    const auto b = static_cast<unsigned char>(text[i]);
    if ((b < 0x20 && b != '\t' && b != '\n' && b != '\r') || b == 0x7f) {
      return std::pair{i, "control character " + hex(b) + ": YAML text holds none but tab and line breaks"};
    }
  }
  if (invalid < text.size()) {
    return std::pair{invalid, "byte " + hex(static_cast<unsigned char>(text[invalid])) +
                                  " is not UTF-8 (mocapd reads UTF-8 YAML only)"};
  }
  return std::nullopt;
}

}  // namespace

std::string quote_for_error(std::string_view text) { return "'" + printable(text) + "'"; }

void rethrow_as_config_errors(const std::string& source) {
  try {
    throw;
  } catch (const ConfigErrors&) {
    throw;
  } catch (const std::exception& e) {
    throw ConfigErrors({{source, 0, "", std::string("cannot be read: ") + e.what()}});
  } catch (...) {
    throw ConfigErrors({{source, 0, "", "cannot be read: unknown exception"}});
  }
}

bool Range::contains(double v) const { return (min_open ? v > min : v >= min) && v <= max; }

std::string Range::text() const {
  if (min == std::numeric_limits<double>::lowest() && max == std::numeric_limits<double>::max()) {
    return "a finite number";
  }
  return std::string(min_open ? "> " : ">= ") + filters::format_value(min) +
         " and <= " + filters::format_value(max);
}

// --- YamlMap ---------------------------------------------------------------------------------------

std::string YamlMap::path(std::string_view key) const { return join(path_, printable(key)); }

const YAML::Node* YamlMap::find(std::string_view key) const {
  const auto it =
      std::find_if(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.key == key; });
  return it != entries_.end() ? &it->value : nullptr;
}

bool YamlMap::require(std::initializer_list<const char*> keys) const {
  bool all = true;
  for (const char* key : keys) {
    if (find(key) != nullptr) continue;
    reader_->error(node_, path(key), "missing");
    all = false;
  }
  return all;
}

void YamlMap::error(std::string_view key, const std::string& message) const {
  const YAML::Node* value = find(key);
  reader_->error(value != nullptr ? *value : node_, path(key), message);
}

bool YamlMap::read(std::string_view key, std::string& out) const {
  return read_with(key, out, [&](const YAML::Node& n, const std::string& p) { return reader_->text(n, p); });
}

bool YamlMap::read_name(std::string_view key, std::string& out) const {
  return read_with(key, out, [&](const YAML::Node& n, const std::string& p) { return reader_->name(n, p); });
}

bool YamlMap::read(std::string_view key, bool& out) const {
  return read_with(key, out,
                   [&](const YAML::Node& n, const std::string& p) { return reader_->boolean(n, p); });
}

bool YamlMap::read(std::string_view key, double& out, Range range) const {
  return read_with(key, out,
                   [&](const YAML::Node& n, const std::string& p) { return reader_->number(n, p, range); });
}

bool YamlMap::read(std::string_view key, int& out, IntRange range) const {
  return read_with(key, out,
                   [&](const YAML::Node& n, const std::string& p) { return reader_->integer(n, p, range); });
}

bool YamlMap::read_ipv4(std::string_view key, std::string& out) const {
  return read_with(key, out, [&](const YAML::Node& n, const std::string& p) { return reader_->ipv4(n, p); });
}

bool YamlMap::read_ipv4_list(std::string_view key, std::vector<std::string>& out) const {
  return read_with(key, out,
                   [&](const YAML::Node& n, const std::string& p) { return reader_->ipv4_list(n, p); });
}

std::optional<YamlMap> YamlMap::map(std::string_view key) const {
  const YAML::Node* value = find(key);
  if (value == nullptr) return std::nullopt;
  return reader_->map(*value, path(key));
}

std::optional<YamlMap> YamlMap::map(std::string_view key, std::initializer_list<const char*> known) const {
  return map(key, std::vector<std::string>(known.begin(), known.end()));
}

std::optional<YamlMap> YamlMap::map(std::string_view key, const std::vector<std::string>& known) const {
  const YAML::Node* value = find(key);
  if (value == nullptr) return std::nullopt;
  return reader_->map(*value, path(key), known);
}

// --- YamlReader ------------------------------------------------------------------------------------

YamlReader::YamlReader(std::string_view text, std::string source) : source_(std::move(source)) {
  parse(text);
}

YamlReader YamlReader::from_file(const std::filesystem::path& path) { return *read_file(path, false); }

std::optional<YamlReader> YamlReader::from_file_if_exists(const std::filesystem::path& path) {
  return read_file(path, true);
}

std::optional<YamlReader> YamlReader::read_file(const std::filesystem::path& path, bool missing_is_none) {
  const FileBytes file = read_bounded_file(path);
  if (file.missing && missing_is_none) return std::nullopt;
  YamlReader reader(path.string());
  if (file.error.empty()) {
    reader.parse(file.text);
  } else {
    reader.error_at_line(0, "", file.error);
  }
  return reader;
}

void YamlReader::parse(std::string_view text) {
  if (text.size() > kYamlMaxBytes) {
    error_at_line(0, "", "too big: more than " + std::to_string(kYamlMaxBytes) + " bytes (1 MiB)");
    return;
  }
  if (const auto bad = find_bad_byte(text)) {
    const auto [offset, what] = *bad;
    const std::size_t line_end = text.rfind('\n', offset);  // the byte itself is no line break
    const std::size_t column = line_end == std::string_view::npos ? offset + 1 : offset - line_end;
    const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(offset), '\n');
    error_at_line(static_cast<int>(line), "", "column " + std::to_string(column) + ": " + what);
    return;
  }
  const std::string copy(text);
  try {
    {
      std::istringstream in(copy);
      YAML::Parser parser(in);
      DocumentLimits limits;
      while (parser.HandleNextDocument(limits)) {
      }
    }
    root_ = YAML::Load(copy);
  } catch (const LimitExceeded& e) {
    error_at_line(e.line, "", e.what());
  } catch (const YAML::ParserException& e) {
    error_at_line(std::max(e.mark.line + 1, 0), "", "YAML syntax: " + e.msg);
  } catch (const std::exception& e) {
    error_at_line(0, "", std::string("cannot parse: ") + e.what());
  }
  if (has_errors()) root_ = YAML::Node();
}

std::optional<YamlMap> YamlReader::map(const YAML::Node& node, const std::string& path) {
  if (!node.IsMap()) {
    error(node, path, "expected a mapping, not " + kind_of(node));
    return std::nullopt;
  }
  std::vector<YamlMap::Entry> entries;
  std::set<std::string, std::less<>> seen;
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) {
      error(kv.first, path, "a key must be text, not " + kind_of(kv.first));
      continue;
    }
    const std::string& key = kv.first.Scalar();
    if (!is_utf8(key)) {
      error(kv.first, path, "a key " + quote_for_error(key) + " " + kNotUtf8);
      continue;
    }
    if (!seen.insert(key).second) {
      error(kv.first, join(path, printable(key)), "duplicate key");
      continue;
    }
    entries.push_back({key, kv.first, kv.second});
  }
  return YamlMap(*this, node, path, std::move(entries));
}

std::optional<YamlMap> YamlReader::map(const YAML::Node& node, const std::string& path,
                                       std::initializer_list<const char*> known) {
  return map(node, path, std::vector<std::string>(known.begin(), known.end()));
}

std::optional<YamlMap> YamlReader::map(const YAML::Node& node, const std::string& path,
                                       const std::vector<std::string>& known) {
  auto m = map(node, path);
  if (!m) return m;
  std::string list;
  for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
  std::erase_if(m->entries_, [&](const YamlMap::Entry& e) {
    if (std::find(known.begin(), known.end(), e.key) != known.end()) return false;
    error(e.key_node, m->path(e.key), "unknown key (known: " + list + ")");
    return true;
  });
  return m;
}

std::optional<std::vector<YAML::Node>> YamlReader::list(const YAML::Node& node, const std::string& path) {
  if (!node.IsSequence()) {
    error(node, path, "expected a list, not " + kind_of(node));
    return std::nullopt;
  }
  std::vector<YAML::Node> items;
  for (const auto& item : node) items.push_back(item);
  return items;
}

bool YamlReader::expect_scalar(const YAML::Node& node, const std::string& path, const char* what) {
  if (node.IsScalar()) return true;
  error(node, path, std::string("expected ") + what + ", not " + kind_of(node));
  return false;
}

std::optional<std::string> YamlReader::text(const YAML::Node& node, const std::string& path) {
  if (!expect_scalar(node, path, "text")) return std::nullopt;
  if (is_utf8(node.Scalar())) return node.Scalar();
  error(node, path, quote_for_error(node.Scalar()) + " " + kNotUtf8);
  return std::nullopt;
}

std::optional<std::string> YamlReader::name(const YAML::Node& node, const std::string& path) {
  auto value = text(node, path);
  if (!value) return std::nullopt;
  if (const auto problem = text::name_problem(*value, text::kNameLength)) {
    error(node, path, quote_for_error(*value) + " is not a name: " + *problem);
    return std::nullopt;
  }
  return value;
}

std::optional<bool> YamlReader::boolean(const YAML::Node& node, const std::string& path) {
  if (!expect_scalar(node, path, "true or false")) return std::nullopt;
  bool value = false;
  if (YAML::convert<bool>::decode(node, value)) return value;
  error(node, path, quote_for_error(node.Scalar()) + " is not true or false");
  return std::nullopt;
}

std::optional<double> YamlReader::number(const YAML::Node& node, const std::string& path, Range range) {
  if (!expect_scalar(node, path, "a number")) return std::nullopt;
  double value = 0.0;
  switch (parse_real(node.Scalar(), value)) {
    case RealParse::kNotANumber:
      error(node, path, quote_for_error(node.Scalar()) + " is not a number");
      return std::nullopt;
    case RealParse::kBeyondDouble:
      error(node, path, quote_for_error(node.Scalar()) + " is beyond the range of a double");
      return std::nullopt;
    case RealParse::kOk:
      break;
  }
  if (!range.contains(value)) {
    error(node, path, "must be " + range.text() + ", got " + quote_for_error(node.Scalar()));
    return std::nullopt;
  }
  return value;
}

std::optional<int> YamlReader::integer(const YAML::Node& node, const std::string& path, IntRange range) {
  if (!expect_scalar(node, path, "an integer")) return std::nullopt;
  bool beyond = false;
  const auto value = parse_integer(node.Scalar(), beyond);
  if (!value) {
    error(node, path, quote_for_error(node.Scalar()) + " is not an integer");
    return std::nullopt;
  }
  if (beyond || *value < range.min || *value > range.max) {
    error(node, path,
          "must be an integer in " + std::to_string(range.min) + ".." + std::to_string(range.max) + ", got " +
              quote_for_error(node.Scalar()));
    return std::nullopt;
  }
  return static_cast<int>(*value);
}

void YamlReader::report_bad_choice(const YAML::Node& node, const std::string& path,
                                   const std::string& names) {
  error(node, path, quote_for_error(node.Scalar()) + " is not one of " + names);
}

std::optional<std::string> YamlReader::ipv4(const YAML::Node& node, const std::string& path) {
  if (!expect_scalar(node, path, "an IPv4 address")) return std::nullopt;
  if (is_ipv4(node.Scalar())) return node.Scalar();
  error(node, path, quote_for_error(node.Scalar()) + " is not an IPv4 address");
  return std::nullopt;
}

std::optional<std::vector<std::string>> YamlReader::ipv4_list(const YAML::Node& node,
                                                              const std::string& path) {
  const auto items = list(node, path);
  if (!items) return std::nullopt;
  std::vector<std::string> out;
  bool ok = true;
  for (const auto& item : *items) {
    auto address = ipv4(item, path);
    ok = ok && address.has_value();
    if (address) out.push_back(std::move(*address));
  }
  if (!ok) return std::nullopt;
  return out;
}

template <int N>
std::optional<Eigen::Matrix<double, N, 1>> YamlReader::vector(const YAML::Node& node, const std::string& path,
                                                              Range range, const char* shape) {
  if (!node.IsSequence() || node.size() != N) {
    error(node, path, std::string("expected a list of ") + shape);
    return std::nullopt;
  }
  Eigen::Matrix<double, N, 1> v;
  bool ok = true;
  Eigen::Index i = 0;
  for (const auto& item : node) {
    const auto x = number(item, path, range);
    ok = ok && x.has_value();
    v(i++) = x.value_or(0.0);
  }
  if (!ok) return std::nullopt;
  return v;
}

std::optional<Eigen::Vector3d> YamlReader::vector3(const YAML::Node& node, const std::string& path,
                                                   Range range) {
  return vector<3>(node, path, range, "three numbers, e.g. [0, 0, 1]");
}

std::optional<Eigen::Vector4d> YamlReader::vector4(const YAML::Node& node, const std::string& path,
                                                   Range range) {
  return vector<4>(node, path, range, "four numbers, e.g. [1, 0, 0, 0]");
}

void YamlReader::error(const YAML::Node& node, const std::string& key, const std::string& message) {
  error_at_line(line_of(node), key, message);
}

void YamlReader::error_at_line(int line, const std::string& key, const std::string& message) {
  add_error({source_, line, key, message});
}

void YamlReader::add_error(ConfigError error) {
  if (errors_.size() >= kYamlMaxErrors) {
    if (!errors_dropped_) {
      errors_.push_back({source_, 0, "",
                         "more errors left out (at most " + std::to_string(kYamlMaxErrors) + " are listed)"});
    }
    errors_dropped_ = true;
    return;
  }
  errors_.push_back(std::move(error));
}

void YamlReader::throw_errors() {
  if (!errors_.empty()) throw ConfigErrors(std::move(errors_));
}

}  // namespace mocap::server
