// SPDX-License-Identifier: MIT
// A recording's file: created at once, written in whole records at flush, never replacing a take.
#include "mocap/record/record_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "scratch_file.hpp"

namespace mocap::record {
namespace {

using test::read_all;
using test::scratch;

TEST(RecordFile, UnwritablePathFailsAtOnceNamingIt) {
  try {
    RecordFile file("/proc/no-such-dir/x.csv", RecordFile::Mode::kReplace);
    FAIL() << "no error";
  } catch (const RecordError& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/no-such-dir/x.csv: cannot create"), std::string::npos)
        << e.what();
  }
}

TEST(RecordFile, AppendsReachTheFileAtFlush) {
  const auto path = scratch("a.csv");
  RecordFile file(path, RecordFile::Mode::kNew);
  EXPECT_TRUE(std::filesystem::exists(path));
  file.append("h\n");
  file.append("1\n");
  EXPECT_EQ(read_all(path), "");
  EXPECT_EQ(file.size(), 4u);
  file.flush();
  EXPECT_EQ(read_all(path), "h\n1\n");
  file.overwrite(0, "H");
  file.append("2\n");
  file.close();
  EXPECT_EQ(read_all(path), "H\n1\n2\n");
}

TEST(RecordFile, ANewFileNeverReplacesOne) {
  const auto path = scratch("kept.csv");
  std::ofstream(path) << "recorded before\n";
  EXPECT_THROW(RecordFile(path, RecordFile::Mode::kNew), RecordError);
  EXPECT_EQ(read_all(path), "recorded before\n");
  RecordFile(path, RecordFile::Mode::kReplace).close();  // an operator's --out
  EXPECT_EQ(read_all(path), "");
}

TEST(RecordFile, DestructorWritesWhatIsPending) {
  const auto path = scratch("pending.csv");
  {
    RecordFile file(path, RecordFile::Mode::kNew);
    file.append("row\n");
  }
  EXPECT_EQ(read_all(path), "row\n");
}

}  // namespace
}  // namespace mocap::record
