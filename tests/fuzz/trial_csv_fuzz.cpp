// SPDX-License-Identifier: MIT
// libFuzzer: read_trial_csv on arbitrary bytes, the file that mocap-replay, mocap-eval and the CSV import
// read from a user's disk. It must end in a trial whose rows mocap-replay can publish (finite times, and
// stamps that are those times), or in one CsvError naming the source and a line; another exception, a
// crash, a sanitizer report, a hang or a memory blow-up is a bug. Taken as written: times that go backwards
// (replaying a recording's clock glitch to mocapd is a use, Pipeline.BadInputIsRejectedPerSensor) and the
// truth (the evaluator normalises it).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "fuzz_checks.hpp"
#include "mocap/clients/trial_csv.hpp"

namespace {

using mocap::fuzz::require;

void check(const mocap::clients::Trial& trial) {
  require(trial.name == "fuzz", "the trial is not named after its source");
  for (const auto& row : trial.rows) {
    require(std::isfinite(row.t), "a non-finite time");
    require(
        std::abs(static_cast<double>(row.sample.stamp_ns) * 1e-9 - row.t) <= 1e-9 * (1.0 + std::abs(row.t)),
        "a stamp that is not its time");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    check(mocap::clients::read_trial_csv(in, "fuzz"));
  } catch (const mocap::clients::CsvError& e) {
    const std::string what = e.what();
    require(what.rfind("fuzz:", 0) == 0, "an error that does not name the source");
    require(what.find('\n') == std::string::npos, "an error of more than one line");
  }
  return 0;
}
