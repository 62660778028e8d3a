// SPDX-License-Identifier: MIT
// The YAML reader on its own: how each kind of value is spelt and bounded, what a mapping's keys must
// be, and the limits that keep a hostile document or file from costing more than a real one.
#include "config/yaml_reader.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "config/config_loader.hpp"
#include "config/yaml_limits.hpp"
#include "config_errors.hpp"
#include "scratch_directory.hpp"

namespace mocap::server {
namespace {

using test::has_error;

/// "v: VALUE" read as one value of the document's mapping.
struct OneValue {
  explicit OneValue(const std::string& value) : reader("v: " + value + "\n", "v.yaml") {
    EXPECT_FALSE(reader.has_errors()) << value;
    map = reader.map(reader.root(), "");
  }
  YamlReader reader;
  std::optional<YamlMap> map;
};

std::optional<double> number(const std::string& text, Range range = Range::finite()) {
  OneValue v(text);
  double out = -1.0;
  if (!v.map->read("v", out, range)) return std::nullopt;
  return out;
}

std::string number_error(const std::string& text, Range range = Range::finite()) {
  OneValue v(text);
  double out = 0.0;
  EXPECT_FALSE(v.map->read("v", out, range)) << text;
  EXPECT_EQ(out, 0.0) << "a bad value leaves the field as it was";
  return v.reader.errors().empty() ? "" : v.reader.errors()[0].text();
}

TEST(YamlReaderNumber, YamlSpellingsOfReals) {
  EXPECT_EQ(number("1"), 1.0);
  EXPECT_EQ(number("+2.5e-1"), 0.25);
  EXPECT_EQ(number("-.5"), -0.5);
  EXPECT_EQ(number("1."), 1.0);
  EXPECT_EQ(number("1E3"), 1000.0);
  EXPECT_EQ(number("\"3\""), 3.0);  // quoting does not make a number text
  EXPECT_EQ(number("1e-300"), 1e-300);
  EXPECT_EQ(number("-0"), 0.0);
}

TEST(YamlReaderNumber, NotNumbersAndNonFiniteOnesAreErrors) {
  EXPECT_EQ(number_error("inf"), "v.yaml:1: v: 'inf' is not a number");
  EXPECT_EQ(number_error("nan"), "v.yaml:1: v: 'nan' is not a number");
  EXPECT_EQ(number_error("0x10"), "v.yaml:1: v: '0x10' is not a number");
  EXPECT_EQ(number_error("1,5"), "v.yaml:1: v: '1,5' is not a number");
  EXPECT_EQ(number_error("+-1"), "v.yaml:1: v: '+-1' is not a number");
  EXPECT_EQ(number_error("1e999"), "v.yaml:1: v: '1e999' is beyond the range of a double");
  EXPECT_EQ(number_error(".inf"), "v.yaml:1: v: must be a finite number, got '.inf'");
  EXPECT_EQ(number_error("-.Inf"), "v.yaml:1: v: must be a finite number, got '-.Inf'");
  EXPECT_EQ(number_error(".NaN"), "v.yaml:1: v: must be a finite number, got '.NaN'");
  EXPECT_EQ(number_error("~"), "v.yaml:1: v: expected a number, not empty (~)");
  EXPECT_EQ(number_error("[1]"), "v.yaml:1: v: expected a number, not a list");
}

TEST(YamlReaderNumber, RangesIncludeOrExcludeTheirBounds) {
  const Range positive = Range::above(0, 1);
  EXPECT_EQ(number_error("0", positive), "v.yaml:1: v: must be > 0 and <= 1, got '0'");
  EXPECT_EQ(number("1e-300", positive), 1e-300);
  EXPECT_EQ(number("1", positive), 1.0);
  EXPECT_EQ(number_error("1.0000001", positive), "v.yaml:1: v: must be > 0 and <= 1, got '1.0000001'");
  const Range closed = Range::closed(0.05, 3600);
  EXPECT_EQ(number("0.05", closed), 0.05);
  EXPECT_EQ(number_error("0.049", closed), "v.yaml:1: v: must be >= 0.05 and <= 3600, got '0.049'");
}

std::string integer_error(const std::string& text) {
  OneValue v(text);
  int out = -1;
  EXPECT_FALSE(v.map->read("v", out, IntRange{0, 232})) << text;
  EXPECT_EQ(out, -1);
  return v.reader.errors().empty() ? "" : v.reader.errors()[0].message;
}

TEST(YamlReaderInteger, DecimalIntegersInTheirRange) {
  for (const auto& [text, want] :
       std::vector<std::pair<std::string, int>>{{"7", 7}, {"+7", 7}, {"-0", 0}, {"232", 232}}) {
    OneValue v(text);
    int out = -1;
    EXPECT_TRUE(v.map->read("v", out, IntRange{0, 232})) << text;
    EXPECT_EQ(out, want) << text;
  }
  EXPECT_EQ(integer_error("233"), "must be an integer in 0..232, got '233'");
  EXPECT_EQ(integer_error("-1"), "must be an integer in 0..232, got '-1'");
  EXPECT_EQ(integer_error("9223372036854775808"), "must be an integer in 0..232, got '9223372036854775808'");
  EXPECT_EQ(integer_error("1.0"), "'1.0' is not an integer");
  EXPECT_EQ(integer_error("1e3"), "'1e3' is not an integer");
  EXPECT_EQ(integer_error("0x10"), "'0x10' is not an integer");
  EXPECT_EQ(integer_error("{}"), "expected an integer, not a mapping");
}

TEST(YamlReaderText, BooleansAndChoices) {
  for (const auto& [text, want] :
       std::vector<std::pair<std::string, bool>>{{"true", true}, {"yes", true}, {"off", false}}) {
    OneValue v(text);
    bool out = !want;
    EXPECT_TRUE(v.map->read("v", out)) << text;
    EXPECT_EQ(out, want) << text;
  }
  OneValue maybe("maybe");
  bool out = false;
  EXPECT_FALSE(maybe.map->read("v", out));
  EXPECT_TRUE(has_error(maybe.reader.errors(), "v.yaml", 1, "v", "'maybe' is not true or false"));

  enum class Colour { kRed, kGreen };
  constexpr Choice<Colour> kColours[] = {{"red", Colour::kRed}, {"green", Colour::kGreen}};
  OneValue green("green");
  Colour c = Colour::kRed;
  EXPECT_TRUE(green.map->read("v", c, kColours));
  EXPECT_EQ(c, Colour::kGreen);
  OneValue blue("blue");
  EXPECT_FALSE(blue.map->read("v", c, kColours));
  EXPECT_TRUE(has_error(blue.reader.errors(), "v.yaml", 1, "v", "'blue' is not one of red, green"));
}

TEST(YamlReaderText, TagsAreIgnored) {
  OneValue v("!!binary aGVsbG8=");
  std::string out;
  EXPECT_TRUE(v.map->read("v", out));
  EXPECT_EQ(out, "aGVsbG8=");
}

TEST(YamlReaderIpv4, DottedQuadsOnly) {
  for (const char* good : {"0.0.0.0", "255.255.255.255", "10.0.0.1", "192.168.100.9"}) {
    OneValue v(good);
    std::string out;
    EXPECT_TRUE(v.map->read_ipv4("v", out)) << good;
    EXPECT_EQ(out, good);
  }
  for (const char* bad : {"256.0.0.1", "1.2.3", "1.2.3.4.5", "01.2.3.4", "1..2.3", "-1.2.3.4", "1.2.3.-4",
                          "a.b.c.d", "1.2.3.4/24", "localhost", "1.2.3.1000", "''"}) {
    OneValue v(bad);
    std::string out = "kept";
    EXPECT_FALSE(v.map->read_ipv4("v", out)) << bad;
    EXPECT_EQ(out, "kept");
    ASSERT_EQ(v.reader.errors().size(), 1u) << bad;
    EXPECT_NE(v.reader.errors()[0].message.find("is not an IPv4 address"), std::string::npos) << bad;
  }
  OneValue list("[1.2.3.4, 5.6.7.8]");
  std::vector<std::string> out;
  EXPECT_TRUE(list.map->read_ipv4_list("v", out));
  EXPECT_EQ(out, (std::vector<std::string>{"1.2.3.4", "5.6.7.8"}));
}

TEST(YamlReaderVector, CountsAndNumbers) {
  YamlReader reader("a: [1, 2, 3]\nb: [1, 2]\nc: [1, x, 3]\nd: [1, 0, 0, 0]\ne: 1\n", "vec.yaml");
  const auto m = reader.map(reader.root(), "");
  EXPECT_EQ(reader.vector3(*m->find("a"), "a", Range::finite()), Eigen::Vector3d(1, 2, 3));
  EXPECT_FALSE(reader.vector3(*m->find("b"), "b", Range::finite()));
  EXPECT_FALSE(reader.vector3(*m->find("c"), "c", Range::finite()));
  EXPECT_EQ(reader.vector4(*m->find("d"), "d", Range::closed(-1, 1)), Eigen::Vector4d(1, 0, 0, 0));
  EXPECT_FALSE(reader.vector3(*m->find("d"), "d", Range::finite()));
  EXPECT_FALSE(reader.vector3(*m->find("e"), "e", Range::finite()));
  EXPECT_TRUE(has_error(reader.errors(), "vec.yaml", 2, "b", "three numbers"));
  EXPECT_TRUE(has_error(reader.errors(), "vec.yaml", 3, "c", "'x' is not a number"));
  EXPECT_TRUE(has_error(reader.errors(), "vec.yaml", 4, "d", "three numbers"));
  EXPECT_TRUE(has_error(reader.errors(), "vec.yaml", 5, "e", "three numbers"));
  EXPECT_EQ(reader.errors().size(), 4u);
}

TEST(YamlReaderVector, DirectionsAreNormalisedWithoutOverflow) {
  YamlReader reader("a: down\nb: [0, 0, -3]\nc: [1e308, 1e308, 0]\nd: [1e-10, 0, 0]\ne: sideways\n",
                    "dir.yaml");
  const auto m = reader.map(reader.root(), "");
  EXPECT_EQ(read_direction(reader, *m->find("a"), "a"), Eigen::Vector3d(0, 0, -1));
  EXPECT_EQ(read_direction(reader, *m->find("b"), "b"), Eigen::Vector3d(0, 0, -1));
  const auto c = read_direction(reader, *m->find("c"), "c");
  ASSERT_TRUE(c);
  EXPECT_NEAR((*c - Eigen::Vector3d(1, 1, 0) / std::sqrt(2.0)).norm(), 0.0, 1e-15);
  EXPECT_FALSE(read_direction(reader, *m->find("d"), "d"));
  EXPECT_FALSE(read_direction(reader, *m->find("e"), "e"));
  EXPECT_TRUE(has_error(reader.errors(), "dir.yaml", 4, "d", "must not be zero"));
  EXPECT_TRUE(has_error(reader.errors(), "dir.yaml", 5, "e", "'sideways' is not one of"));
}

TEST(YamlReaderMap, KeysAreTextEachOnceAndKnown) {
  YamlReader reader("a: 1\n[b]: 2\n~: 3\na: 4\nc: 5\n", "keys.yaml");
  const auto m = reader.map(reader.root(), "top", {"a", "b"});
  ASSERT_TRUE(m);
  ASSERT_EQ(m->entries().size(), 1u);  // the first a; the rest are reported and left out
  EXPECT_EQ(m->entries()[0].key, "a");
  EXPECT_EQ(m->entries()[0].value.Scalar(), "1");
  const auto& errors = reader.errors();
  EXPECT_TRUE(has_error(errors, "keys.yaml", 2, "top", "a key must be text, not a list"));
  EXPECT_TRUE(has_error(errors, "keys.yaml", 3, "top", "a key must be text, not empty (~)"));
  EXPECT_TRUE(has_error(errors, "keys.yaml", 4, "top.a", "duplicate key"));
  EXPECT_TRUE(has_error(errors, "keys.yaml", 5, "top.c", "unknown key (known: a, b)"));
  EXPECT_EQ(errors.size(), 4u);
  EXPECT_FALSE(m->require({"a", "b"}));
  EXPECT_TRUE(has_error(reader.errors(), "keys.yaml", 1, "top.b", "missing"));
}

TEST(YamlReaderErrors, AtMostAHundredAreKept) {
  std::string text;
  for (int i = 0; i < 150; ++i) text += "k" + std::to_string(i) + ": x\n";
  YamlReader reader(text, "many.yaml");
  const auto m = reader.map(reader.root(), "");
  for (const auto& e : m->entries()) {
    double unused = 0.0;
    m->read(e.key, unused, Range::finite());
  }
  ASSERT_EQ(reader.errors().size(), kYamlMaxErrors + 1);
  EXPECT_EQ(reader.errors().back().text(), "many.yaml: more errors left out (at most 100 are listed)");
}

TEST(YamlReaderErrors, QuotedTextIsOneShortLine) {
  EXPECT_EQ(quote_for_error("a\nb\x01"), "'a\\x0ab\\x01'");
  EXPECT_EQ(quote_for_error(std::string(100, 'x')), "'" + std::string(60, 'x') + "...'");
  // 59 bytes and a two-byte character: the character is not cut in half.
  EXPECT_EQ(quote_for_error(std::string(59, 'x') + "\xc3\xa9" + "y"),
            "'" + std::string(59, 'x') + "\xc3\xa9...'");
  EXPECT_EQ(quote_for_error("a\x85\xff"), "'a\\x85\\xff'");  // bytes that are not UTF-8
  // Keys from the file are escaped in paths too.
  YamlReader reader("\"a\\nb\": x\n", "k.yaml");
  const auto m = reader.map(reader.root(), "top");
  EXPECT_EQ(m->path(m->entries()[0].key), "top.a\\x0ab");
}

std::string list_of(std::size_t items) {
  std::string text = "[";
  for (std::size_t i = 0; i < items; ++i) text += i ? ",1" : "1";
  return text + "]";
}

TEST(YamlReaderLimits, EachLimitIsInclusive) {
  // Size: exactly kYamlMaxBytes is read.
  std::string big = "a: 1\n#";
  big += std::string(kYamlMaxBytes - big.size(), 'x');
  EXPECT_FALSE(YamlReader(big, "big.yaml").has_errors());
  EXPECT_TRUE(has_error(YamlReader(big + "x", "big.yaml").errors(), "big.yaml", 0, "", "too big"));
  // Depth.
  const auto nested = [](int depth) { return std::string(depth, '[') + std::string(depth, ']'); };
  EXPECT_FALSE(YamlReader(nested(kYamlMaxDepth), "deep.yaml").has_errors());
  EXPECT_TRUE(has_error(YamlReader(nested(kYamlMaxDepth + 1), "deep.yaml").errors(), "deep.yaml", 1, "",
                        "deeper than 64"));
  // Nodes: the list and its items.
  EXPECT_FALSE(YamlReader(list_of(kYamlMaxNodes - 1), "nodes.yaml").has_errors());
  EXPECT_TRUE(has_error(YamlReader(list_of(kYamlMaxNodes), "nodes.yaml").errors(), "nodes.yaml", 1, "",
                        "more than 100000 nodes"));
}

TEST(YamlReaderLimits, AliasesCountAsWhatTheyStandFor) {
  // 1 + 50001 nodes, and the alias stands for 50000 more.
  const std::string text = "a: &a " + list_of(49'998) + "\nb: *a\n";
  EXPECT_TRUE(
      has_error(YamlReader(text, "alias.yaml").errors(), "alias.yaml", 2, "", "more than 100000 nodes"));
  EXPECT_FALSE(YamlReader("a: &a [1, 2]\nb: *a\nc: *a\n", "alias.yaml").has_errors());
  EXPECT_TRUE(has_error(YamlReader("a: &a { b: [*a] }\n", "self.yaml").errors(), "self.yaml", 1, "",
                        "contains itself"));
}

using YamlFile = test::ScratchDirectoryTest;

TEST_F(YamlFile, MissingFile) {
  EXPECT_FALSE(YamlReader::from_file_if_exists(dir_ / "none.yaml").has_value());
  const auto path = dir_ / "none.yaml";
  EXPECT_TRUE(has_error(YamlReader::from_file(path).errors(), path.string(), 0, "",
                        "cannot open file: No such file or directory"));
}

// A FIFO nobody writes to must not block open() or read().
TEST_F(YamlFile, FifoWithoutWriterIsAnEmptyDocument) {
  const auto path = dir_ / "fifo.yaml";
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
  const YamlReader reader = YamlReader::from_file(path);
  EXPECT_FALSE(reader.has_errors());
  EXPECT_FALSE(reader.root().IsDefined() && !reader.root().IsNull());
}

// An endless file is read only up to the limit.
TEST_F(YamlFile, EndlessFileIsTooBig) {
  EXPECT_TRUE(has_error(YamlReader::from_file("/dev/zero").errors(), "/dev/zero", 0, "", "too big"));
}

}  // namespace
}  // namespace mocap::server
