// SPDX-License-Identifier: MIT
// config/README.md's key tables against the key table of the loader (config_keys.hpp): every scalar key
// has its row, under its section's heading, with the table's default, range, SIGHUP and meaning, so that
// the page cannot drift from what mocapd reads, prints and reloads.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "config/config_keys.hpp"

namespace mocap::server {
namespace {

/// The cells of a markdown table row, split at the bars that are not escaped (`\|` is text), trimmed.
std::vector<std::string> cells_of(const std::string& row) {
  std::vector<std::string> cells;
  std::string cell;
  for (std::size_t i = 1; i < row.size(); ++i) {
    if (row[i] == '|' && row[i - 1] != '\\') {
      const auto first = cell.find_first_not_of(' ');
      const auto last = cell.find_last_not_of(' ');
      cells.push_back(first == std::string::npos ? "" : cell.substr(first, last - first + 1));
      cell.clear();
    } else {
      cell += row[i];
    }
  }
  return cells;
}

/// Every row of a "| key | default | range | SIGHUP | meaning |" table, by its dotted name: the section
/// is the first `word` of the heading above the table, the key the first cell without its backticks.
std::map<std::string, std::vector<std::string>> documented_rows(std::istream& page) {
  std::map<std::string, std::vector<std::string>> rows;
  std::string section;
  bool in_key_table = false;
  for (std::string line; std::getline(page, line);) {
    if (line.starts_with("### `")) {
      section = line.substr(5, line.find('`', 5) - 5);
      in_key_table = false;
    } else if (line == "| key | default | range | SIGHUP | meaning |") {
      in_key_table = true;
    } else if (!line.starts_with("|")) {
      in_key_table = false;
    } else if (in_key_table && line.starts_with("| `")) {
      auto cells = cells_of(line);
      const std::string key = cells[0].substr(1, cells[0].rfind('`') - 1);
      cells.erase(cells.begin());
      rows[section + "." + key] = cells;
    }
  }
  return rows;
}

TEST(ConfigKeysDoc, EveryScalarKeyHasItsRowInTheReadme) {
  std::ifstream page(MOCAP_CONFIG_DIR "/README.md");
  ASSERT_TRUE(page) << MOCAP_CONFIG_DIR "/README.md";
  const auto rows = documented_rows(page);
  for (const KeyDoc& key : documented_keys()) {
    const auto row = rows.find(key.name);
    if (row == rows.end()) {
      ADD_FAILURE() << key.name << ": no row in config/README.md; expected\n| `"
                    << key.name.substr(key.name.find('.') + 1) << "` | " << key.default_text << " | "
                    << key.range_text << " | " << key.reload_text << " | " << key.doc << " |";
      continue;
    }
    ASSERT_EQ(row->second.size(), 4u) << key.name;
    EXPECT_EQ(row->second[0], key.default_text) << key.name << ": default";
    EXPECT_EQ(row->second[1], key.range_text) << key.name << ": range";
    EXPECT_EQ(row->second[2], key.reload_text) << key.name << ": SIGHUP";
    EXPECT_EQ(row->second[3], key.doc) << key.name << ": meaning";
  }
}

/// What the test reads a page as: a row that differs in one cell, or is missing, must fail it.
TEST(ConfigKeysDoc, TheReadmeParserSeesEachCellOfARow) {
  std::istringstream page(
      "### `server` (x)\n"
      "| key | default | range | SIGHUP | meaning |\n"
      "|---|---|---|---|---|\n"
      "| `stale_after_s` | 0.5 | [0.01, 3600] | yes | a \\| b |\n"
      "\n"
      "| `outside` | 1 | 2 | 3 | 4 |\n");
  const auto rows = documented_rows(page);
  ASSERT_EQ(rows.size(), 1u);
  const std::vector<std::string> expected{"0.5", "[0.01, 3600]", "yes", "a \\| b"};
  EXPECT_EQ(rows.at("server.stale_after_s"), expected);
}

}  // namespace
}  // namespace mocap::server
