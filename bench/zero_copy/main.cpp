// SPDX-License-Identifier: MIT
// mocap-bench-zero-copy: does an unkeyed, fixed-size batch with data-sharing beat mocapd's keyed ImuBatch
// over the SHM transport? Between two processes on this host (this one writes, a copy of itself
// started with --role reader takes), A hubs × 17 samples per tick at 1 kHz, each sample stamped with the
// steady clock right before its batch's write. Per variant: write → take latency of every sample, losses
// by each hub's batch sequence, and the CPU time of writer and reader. The variants alternate within each
// round (--repeat), so a noisy machine hits both alike; medians over the rounds are the result.
// How to run it: docs/performance.md; its figures: docs/results/2026-12-zero-copy.md.
#include <cstdio>
#include <exception>
#include <string>

#include "mocap/program/command_line.hpp"
#include "mocap/program/exit_codes.hpp"
#include "mocap/program/stop_signals.hpp"
#include "reader.hpp"
#include "rounds.hpp"

namespace {
namespace program = mocap::program;
namespace zc = mocap::bench::zero_copy;
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "mocap-bench-zero-copy: A hubs x 17 samples at 1 kHz between two processes, mocapd's keyed ImuBatch "
      "over SHM against an unkeyed plain batch with data-sharing and loan_sample, in alternating rounds"};
  program::add_conventions(
      app, "mocap-bench-zero-copy",
      "Starts its reader as a second process (itself with --role reader; logs in --log-dir) on --domain. "
      "Prints a table per pass, the medians over rounds and one JSON line per variant. Exits 0 when "
      "measured (losses are reported, not an error), 4 when the reader did not match within --timeout, 3 "
      "when a DDS entity could not be created, the reader failed or data-sharing was not in use.");
  zc::Options o;
  std::string role = "bench";
  std::string variant = "keyed";
  std::string result_file;
  app.add_option("--actors", o.load.actors, "hubs (actors), 17 samples each per tick")
      ->check(CLI::Range(1, 100));
  app.add_option("--duration", o.load.duration_s, "measured seconds per pass")
      ->check(CLI::Range(0.1, 3600.0));
  app.add_option("--warmup", o.load.warmup_s, "seconds written first and not counted")
      ->check(CLI::Range(0.1, 60.0));
  app.add_option("--repeat", o.repeat, "rounds (each: both variants); medians over them")
      ->check(CLI::Range(1, 20));
  app.add_option("--depth", o.load.depth, "keep_last batches per hub")->check(CLI::Range(1, 1000));
  app.add_option("--domain", o.load.domain, "DDS domain")->capture_default_str()->check(CLI::Range(0, 232));
  app.add_option("--timeout", o.timeout_s, "seconds to wait for the reader to match")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 120.0));
  app.add_option("--log-dir", o.log_dir,
                 "where the reader's logs and results go (default: a new directory "
                 "under /tmp)");
  // The reader process's side of the command line; not for people.
  app.add_option("--role", role)->check(CLI::IsMember({"bench", "reader"}))->group("");
  app.add_option("--variant", variant)->check(CLI::IsMember({"keyed", "plain"}))->group("");
  app.add_option("--result", result_file)->group("");
  if (const auto rc = program::parse_command_line(app, argc, argv)) return *rc;
  if (role == "reader" && result_file.empty()) {
    std::fprintf(stderr, "mocap-bench-zero-copy: --role reader needs --result\n");
    return program::kExitUsage;
  }
  program::install_stop_signals();
  try {
    if (role == "reader")
      return zc::run_reader(o.load, variant == "plain" ? zc::Variant::kPlain : zc::Variant::kKeyed,
                            result_file);
    return zc::run_rounds(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mocap-bench-zero-copy: %s\n", e.what());
    return program::kExitRuntime;
  }
}
