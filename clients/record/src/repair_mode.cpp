// SPDX-License-Identifier: MIT
// mocap-record --repair FILE...: each recording cut after its last whole line, a BVH's `Frames:` set to
// what it holds; one line per file on stdout.
#include <cstdio>

#include "mocap/program/exit_codes.hpp"
#include "mocap/record/record_file.hpp"
#include "mocap/record/repair.hpp"
#include "modes.hpp"

namespace mocap::record {

int repair_files(const std::vector<std::filesystem::path>& files) {
  int rc = program::kExitOk;
  for (const auto& path : files) {
    try {
      const auto r = repair_recording(path);
      std::string frames;
      if (r.frames) {
        frames =
            "; " + std::to_string(*r.frames) + " frames" + (r.frames_rewritten ? " (Frames: rewritten)" : "");
      }
      std::printf("%s: %s%s\n", path.c_str(),
                  r.cut_bytes > 0
                      ? ("cut a torn last line of " + std::to_string(r.cut_bytes) + " bytes").c_str()
                      : "ends with a whole line",
                  frames.c_str());
    } catch (const RepairError& e) {
      std::fprintf(stderr, "mocap-record: %s\n", e.what());
      rc = std::max(rc, program::kExitConfig);
    } catch (const RecordError& e) {
      std::fprintf(stderr, "mocap-record: %s\n", e.what());
      rc = program::kExitRuntime;
    }
  }
  std::fflush(stdout);
  return rc;
}

}  // namespace mocap::record
