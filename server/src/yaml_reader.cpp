// SPDX-License-Identifier: MIT
#include "mocap/server/yaml_reader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <utf8.h>
#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>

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

/// Thrown by DocumentLimits to stop the parser at the first limit crossed.
struct LimitExceeded : std::runtime_error {
  LimitExceeded(const YAML::Mark& mark, const std::string& message)
      : std::runtime_error(message), line(mark.line + 1) {}
  int line;
};

/// Watches the parser's events before yaml-cpp builds the tree, which it would do however deep or
/// self-referring the document: one document, bounded depth, a bounded number of nodes with every alias
/// counted as the nodes it stands for (the tree shares them, but whoever walks it does not), and no alias
/// inside the node it names (a structure that contains itself never ends for a walker).
class DocumentLimits final : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents_ > 1) throw LimitExceeded(mark, "a second YAML document: the file must hold one");
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override { leaf(mark, anchor); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    const auto it = anchors_.find(anchor);
    if (it != anchors_.end() && !it->second) {
      throw LimitExceeded(mark, "an alias inside the node it names: a structure that contains itself");
    }
    count(mark, it != anchors_.end() ? *it->second : 1);
  }
  void OnScalar(const YAML::Mark& mark, const std::string& /*tag*/, YAML::anchor_t anchor,
                const std::string& /*value*/) override {
    leaf(mark, anchor);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string& /*tag*/, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value /*style*/) override {
    open(mark, anchor);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string& /*tag*/, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value /*style*/) override {
    open(mark, anchor);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Open {
    YAML::anchor_t anchor;
    std::size_t first_node;
  };

  void count(const YAML::Mark& mark, std::size_t nodes) {
    nodes_ += nodes;
    if (nodes_ > kYamlMaxNodes) {
      throw LimitExceeded(mark, "more than " + std::to_string(kYamlMaxNodes) +
                                    " nodes, counting each alias as the nodes it stands for");
    }
  }
  void leaf(const YAML::Mark& mark, YAML::anchor_t anchor) {
    count(mark, 1);
    if (anchor != YAML::NullAnchor) anchors_[anchor] = 1;
  }
  void open(const YAML::Mark& mark, YAML::anchor_t anchor) {
    if (open_.size() >= static_cast<std::size_t>(kYamlMaxDepth)) {
      throw LimitExceeded(
          mark, "lists and mappings nested deeper than " + std::to_string(kYamlMaxDepth) + " levels");
    }
    count(mark, 1);
    open_.push_back({anchor, nodes_ - 1});
    if (anchor != YAML::NullAnchor) anchors_[anchor] = std::nullopt;  // open: an alias now is recursion
  }
  void close() {
    const Open done = open_.back();
    open_.pop_back();
    if (done.anchor != YAML::NullAnchor) anchors_[done.anchor] = nodes_ - done.first_node;
  }

  int documents_ = 0;
  std::size_t nodes_ = 0;
  std::vector<Open> open_;
  std::map<YAML::anchor_t, std::optional<std::size_t>> anchors_;  ///< nodes each anchor stands for
};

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

/// A real in YAML's spelling: decimal, or [-+].inf and .nan in their three cases.
enum class RealParse { kOk, kNotANumber, kBeyondDouble };
RealParse parse_real(std::string_view s, double& out) {
  static const std::set<std::string_view> kInf = {".inf", ".Inf", ".INF"};
  static const std::set<std::string_view> kNan = {".nan", ".NaN", ".NAN"};
  const bool negative = !s.empty() && s[0] == '-';
  const std::string_view unsigned_part = !s.empty() && (s[0] == '-' || s[0] == '+') ? s.substr(1) : s;
  if (kInf.contains(unsigned_part)) {
    out = negative ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
    return RealParse::kOk;
  }
  if (kNan.contains(s)) {
    out = std::numeric_limits<double>::quiet_NaN();
    return RealParse::kOk;
  }
  // from_chars also takes inf, nan and infinity, which YAML does not: a number starts with a digit or a dot.
  if (unsigned_part.empty() ||
      !(std::isdigit(static_cast<unsigned char>(unsigned_part[0])) != 0 || unsigned_part[0] == '.')) {
    return RealParse::kNotANumber;
  }
  const std::string_view digits = s[0] == '+' ? unsigned_part : s;  // from_chars takes no '+'
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), out);
  if (ec == std::errc::result_out_of_range) return RealParse::kBeyondDouble;
  return ec == std::errc() && end == digits.data() + digits.size() ? RealParse::kOk : RealParse::kNotANumber;
}

/// A decimal integer with an optional sign; nullopt when it is not one, `beyond` when it is too large.
std::optional<long long> parse_integer(std::string_view s, bool& beyond) {
  const std::string_view digits = !s.empty() && s[0] == '+' ? s.substr(1) : s;
  const std::string_view magnitude = !digits.empty() && digits[0] == '-' ? digits.substr(1) : digits;
  if (magnitude.empty() ||
      !std::all_of(magnitude.begin(), magnitude.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return std::nullopt;
  }
  long long v = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  beyond = ec == std::errc::result_out_of_range;
  if (ec != std::errc() && !beyond) return std::nullopt;
  return v;
}

/// Four dot-separated parts of 1 to 3 digits, each at most 255 and without a leading zero (which some
/// parsers read as octal).
bool is_ipv4(std::string_view text) {
  for (int part = 0; part < 4; ++part) {
    const std::size_t dot = text.find('.');
    if ((part < 3) != (dot != std::string_view::npos)) return false;  // exactly three dots
    const std::string_view digits = text.substr(0, dot);
    if (digits.empty() || digits.size() > 3 || (digits.size() > 1 && digits[0] == '0') ||
        !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      return false;
    }
    int value = 0;
    std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (value > 255) return false;
    text = dot == std::string_view::npos ? std::string_view() : text.substr(dot + 1);
  }
  return true;
}

}  // namespace

FileBytes read_bounded_file(const std::filesystem::path& path) {
  const auto why = [](const char* what) {
    return std::string(what) + ": " + std::generic_category().message(errno);
  };
  FileBytes out;
  // O_NONBLOCK: open() of a FIFO must not wait for a writer; reads block again below.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) {
    out.missing = errno == ENOENT || errno == ENOTDIR;
    out.error = why("cannot open file");
    return out;
  }
  struct stat st {};
  const int flags = ::fcntl(fd, F_GETFL);
  if (::fstat(fd, &st) != 0 || flags < 0 || ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) != 0) {
    out.error = why("cannot read file");
  } else if (S_ISDIR(st.st_mode)) {
    out.error = "is a directory, not a file";
  } else {
    // Read one byte beyond the limit: st_size lies for /proc files and pipes, and a file may grow.
    std::string buffer(kYamlMaxBytes + 1, '\0');
    std::size_t size = 0;
    while (size < buffer.size()) {
      const ssize_t n = ::read(fd, buffer.data() + size, buffer.size() - size);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        out.error = why("cannot read file");
        break;
      }
      if (n == 0) break;
      size += static_cast<std::size_t>(n);
    }
    buffer.resize(size);
    out.text = std::move(buffer);
  }
  ::close(fd);
  return out;
}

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
  auto m = map(node, path);
  if (!m) return m;
  std::string list;
  for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
  std::erase_if(m->entries_, [&](const YamlMap::Entry& e) {
    if (std::any_of(known.begin(), known.end(), [&](const char* k) { return e.key == k; })) return false;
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

std::optional<Eigen::Vector3d> YamlReader::direction(const YAML::Node& node, const std::string& path) {
  static const std::pair<std::string_view, Eigen::Vector3d> kNames[] = {
      {"back", -Eigen::Vector3d::UnitX()},   {"down", -Eigen::Vector3d::UnitZ()},
      {"forward", Eigen::Vector3d::UnitX()}, {"left", Eigen::Vector3d::UnitY()},
      {"right", -Eigen::Vector3d::UnitY()},  {"up", Eigen::Vector3d::UnitZ()}};
  if (node.IsScalar()) {
    for (const auto& [name, axis] : kNames) {
      if (node.Scalar() == name) return axis;
    }
    error(
        node, path,
        quote_for_error(node.Scalar()) + " is not one of back, down, forward, left, right, up or [x, y, z]");
    return std::nullopt;
  }
  auto v = vector3(node, path, Range::finite());
  if (!v) return v;
  // Scaled first, so that no finite vector overflows its norm.
  const double scale = v->cwiseAbs().maxCoeff();
  if (!(scale >= 1e-9)) {
    error(node, path, "must not be zero");
    return std::nullopt;
  }
  return Eigen::Vector3d((*v / scale).normalized());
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
