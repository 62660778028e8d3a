// SPDX-License-Identifier: MIT
#include "rounds.hpp"

#include <stdlib.h>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include "mocap/bench/bench_stats.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/program/exit_codes.hpp"
#include "mocap/program/stop_signals.hpp"
#include "process.hpp"
#include "writer.hpp"

namespace mocap::bench::zero_copy {

namespace {

namespace program = mocap::program;
namespace loadbench = mocap::clients::loadbench;

struct Pass {
  Variant variant = Variant::kKeyed;
  int round = 0;
  std::uint64_t sent = 0;
  std::uint64_t received = 0;
  std::uint64_t lost = 0;
  double p50_us = 0.0;
  double p99_us = 0.0;
  double max_us = 0.0;
  double writer_cpu_us = 0.0;  ///< per sample sent
  double reader_cpu_us = 0.0;  ///< per sample received
  double lag_p99_us = 0.0;
  std::uint64_t write_failures = 0;
  std::uint64_t overwritten = 0;  ///< plain: taken, then found reused by the writer (counted as lost)
  bool reader_in_place = false;   ///< the reader's first sample lay in a data-sharing segment
  bool data_sharing = false;      ///< and in the segment the writer loaned from
  std::string writer_segment;
  std::string reader_taken_from;
};

std::string self_exe() {
  std::error_code ec;
  const auto path = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find this program's path: " + ec.message());
  return path.string();
}

/// Starts the reader, writes the load, collects both sides; returns an exit code (kExitOk if measured).
int run_pass(const Options& o, Variant variant, int round, Pass& pass) {
  const std::string name = std::string(to_string(variant)) + "-" + std::to_string(round);
  const std::string log = o.log_dir + "/reader-" + name + ".log";
  const std::string result_file = o.log_dir + "/reader-" + name + ".json";
  const Load& l = o.load;
  loadbench::Spawned reader(
      {self_exe(), "--role", "reader", "--variant", to_string(variant), "--domain", std::to_string(l.domain),
       "--actors", std::to_string(l.actors), "--duration", std::to_string(l.duration_s), "--warmup",
       std::to_string(l.warmup_s), "--depth", std::to_string(l.depth), "--result", result_file},
      log);
  Writer writer(l, variant);
  if (!writer.wait_matched(std::chrono::milliseconds(std::llround(o.timeout_s * 1000)))) {
    std::fprintf(stderr, "mocap-bench-zero-copy: the %s reader did not match within %.0f s (log: %s)\n",
                 to_string(variant), o.timeout_s, log.c_str());
    return program::kExitTimeout;
  }
  const WriterResult w = writer.run();
  // The reader exits by itself once every hub's last batch arrived; one that lost a last batch is stopped.
  const auto deadline = Clock::now() + std::chrono::milliseconds(std::llround(o.drain_s * 1000));
  while (reader.running() && Clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const int reader_exit = reader.stop(std::chrono::seconds(5));
  if (reader_exit != program::kExitOk) {
    std::fprintf(stderr, "mocap-bench-zero-copy: the %s reader exited with %d (log: %s)\n",
                 to_string(variant), reader_exit, log.c_str());
    return program::kExitRuntime;
  }
  nlohmann::json r;
  try {
    r = nlohmann::json::parse(std::ifstream(result_file));
  } catch (const nlohmann::json::exception& e) {
    std::fprintf(stderr, "mocap-bench-zero-copy: no result from the %s reader (%s; log: %s)\n",
                 to_string(variant), e.what(), log.c_str());
    return program::kExitRuntime;
  }
  pass.variant = variant;
  pass.round = round;
  pass.sent = w.sent;
  pass.received = r["received"];
  pass.lost = pass.sent > pass.received ? pass.sent - pass.received : 0;
  pass.p50_us = r["p50_us"];
  pass.p99_us = r["p99_us"];
  pass.max_us = r["max_us"];
  pass.writer_cpu_us = w.sent > 0 ? 1e6 * w.cpu_s / static_cast<double>(w.sent) : 0.0;
  const double reader_cpu_s = r["cpu_s"];
  pass.reader_cpu_us = pass.received > 0 ? 1e6 * reader_cpu_s / static_cast<double>(pass.received) : 0.0;
  pass.lag_p99_us = w.lag_p99_us;
  pass.write_failures = w.write_failures;
  pass.writer_segment = w.segment;
  pass.reader_taken_from = r["evidence"].value("taken_from", "");
  pass.overwritten = r["evidence"].value("overwritten", std::uint64_t{0});
  pass.reader_in_place = is_data_sharing_segment(pass.reader_taken_from);
  pass.data_sharing = w.loaned_in_shared_pool && pass.reader_in_place && pass.reader_taken_from == w.segment;
  return program::kExitOk;
}

struct Summary {
  std::size_t rounds = 0;
  double sent = 0, received = 0, lost = 0, p50 = 0, p99 = 0, max = 0, writer_cpu = 0, reader_cpu = 0;
  std::uint64_t write_failures = 0;  ///< over all rounds
  std::uint64_t overwritten = 0;     ///< over all rounds
  bool data_sharing = true;          ///< in every round
  bool reader_in_place = false;      ///< in any round
};

Summary summarize(const std::vector<Pass>& passes, Variant variant) {
  std::vector<double> sent, received, lost, p50, p99, max, writer_cpu, reader_cpu;
  Summary s;
  for (const auto& p : passes) {
    if (p.variant != variant) continue;
    sent.push_back(static_cast<double>(p.sent));
    received.push_back(static_cast<double>(p.received));
    lost.push_back(static_cast<double>(p.lost));
    p50.push_back(p.p50_us);
    p99.push_back(p.p99_us);
    max.push_back(p.max_us);
    writer_cpu.push_back(p.writer_cpu_us);
    reader_cpu.push_back(p.reader_cpu_us);
    s.write_failures += p.write_failures;
    s.overwritten += p.overwritten;
    s.data_sharing = s.data_sharing && p.data_sharing;
    s.reader_in_place = s.reader_in_place || p.reader_in_place;
  }
  s.rounds = sent.size();
  s.sent = median(sent);
  s.received = median(received);
  s.lost = median(lost);
  s.p50 = median(p50);
  s.p99 = median(p99);
  s.max = median(max);
  s.writer_cpu = median(writer_cpu);
  s.reader_cpu = median(reader_cpu);
  s.data_sharing = s.data_sharing && s.rounds > 0;
  return s;
}

void print_header(const char* first) {
  std::printf("%-8s %5s %9s %9s %7s %8s %8s %9s %10s %10s %8s %s\n", first, "round", "sent", "received",
              "lost", "p50_us", "p99_us", "max_us", "wr_cpu_us", "rd_cpu_us", "lag_p99", "data_sharing");
}

void print_pass(const Pass& p) {
  std::printf("%-8s %5d %9" PRIu64 " %9" PRIu64 " %7" PRIu64 " %8.0f %8.0f %9.0f %10.3f %10.3f %8.0f %s\n",
              to_string(p.variant), p.round, p.sent, p.received, p.lost, p.p50_us, p.p99_us, p.max_us,
              p.writer_cpu_us, p.reader_cpu_us, p.lag_p99_us, p.data_sharing ? "yes" : "no");
}

}  // namespace

int run_rounds(Options& o) {
  if (o.log_dir.empty()) {
    std::string tmpl = (std::filesystem::temp_directory_path() / "mocap-bench-zero-copy-XXXXXX").string();
    if (mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("cannot create a directory in /tmp");
    o.log_dir = tmpl;
  }
  std::filesystem::create_directories(o.log_dir);
  const Load& l = o.load;
  const double load_start = loadbench::load_average();
  std::printf(
      "mocap-bench-zero-copy: %d hub(s) x %d samples x %.0f Hz = %.0f samples/s, %.1f s (+%.1f s warm-up) "
      "per "
      "pass, %d round(s), domain %d, keep_last %d per hub, best effort, load %.2f, logs %s\n",
      l.actors, kSensors, l.rate_hz, l.rate_hz * kSensors * l.actors, l.duration_s, l.warmup_s, o.repeat,
      l.domain, l.depth, load_start, o.log_dir.c_str());
  std::printf("keyed: mocap::ImuBatch on %s, SHM transport; plain: %s on %s, data-sharing ON + loan_sample\n",
              mocap::dds::kImuBatchTopic, "mocap::zero_copy::PlainImuBatch", kPlainTopic);
  print_header("variant");
  std::fflush(stdout);
  std::vector<Pass> passes;
  for (int round = 1; round <= o.repeat && !program::stop_requested(); ++round) {
    // Alternate which goes first, so neither always runs right after the other's teardown.
    const bool keyed_first = round % 2 == 1;
    for (const Variant v :
         {keyed_first ? Variant::kKeyed : Variant::kPlain, keyed_first ? Variant::kPlain : Variant::kKeyed}) {
      if (program::stop_requested()) break;
      Pass p;
      if (const int rc = run_pass(o, v, round, p)) return rc;
      print_pass(p);
      std::fflush(stdout);
      passes.push_back(p);
    }
  }
  const double load_end = loadbench::load_average();
  const Summary keyed = summarize(passes, Variant::kKeyed);
  const Summary plain = summarize(passes, Variant::kPlain);
  std::printf("\nmedians over rounds (load %.2f -> %.2f)\n", load_start, load_end);
  std::printf("%-8s %6s %9s %9s %7s %8s %8s %9s %10s %10s %s\n", "variant", "rounds", "sent", "received",
              "lost", "p50_us", "p99_us", "max_us", "wr_cpu_us", "rd_cpu_us", "data_sharing");
  for (const auto& [v, s] : {std::pair{Variant::kKeyed, keyed}, std::pair{Variant::kPlain, plain}}) {
    if (s.rounds == 0) continue;  // stopped before its first pass
    std::printf("%-8s %6zu %9.0f %9.0f %7.0f %8.0f %8.0f %9.0f %10.3f %10.3f %s\n", to_string(v), s.rounds,
                s.sent, s.received, s.lost, s.p50, s.p99, s.max, s.writer_cpu, s.reader_cpu,
                s.data_sharing ? "yes" : "no");
  }
  const auto ratio = [](double a, double b) { return b > 0 ? a / b : 0.0; };
  std::printf("plain/keyed: p50 %.2f, p99 %.2f, writer CPU %.2f, reader CPU %.2f\n",
              ratio(plain.p50, keyed.p50), ratio(plain.p99, keyed.p99),
              ratio(plain.writer_cpu, keyed.writer_cpu), ratio(plain.reader_cpu, keyed.reader_cpu));
  if (plain.rounds > 0) {
    const auto& last = *std::find_if(passes.rbegin(), passes.rend(),
                                     [](const Pass& p) { return p.variant == Variant::kPlain; });
    std::printf("data-sharing %s: writer loans in %s, reader takes its loans from %s\n",
                plain.data_sharing ? "in use in every plain round" : "NOT in use",
                last.writer_segment.empty() ? "(no loan)" : last.writer_segment.c_str(),
                last.reader_taken_from.empty() ? "(private memory)" : last.reader_taken_from.c_str());
  }
  for (const auto& [v, s] : {std::pair{Variant::kKeyed, keyed}, std::pair{Variant::kPlain, plain}}) {
    const nlohmann::json j = {{"tool", "mocap-bench-zero-copy"},
                              {"variant", to_string(v)},
                              {"rounds", s.rounds},
                              {"actors", l.actors},
                              {"samples_per_batch", kSensors},
                              {"rate_hz", l.rate_hz},
                              {"duration_s", l.duration_s},
                              {"depth_per_hub", l.depth},
                              {"load_start", load_start},
                              {"load_end", load_end},
                              {"interrupted", program::stop_requested()},
                              {"data_sharing", s.data_sharing},
                              {"reader_in_place", s.reader_in_place},
                              {"sent", s.sent},
                              {"received", s.received},
                              {"lost", s.lost},
                              {"write_failures", s.write_failures},
                              {"overwritten", s.overwritten},
                              {"p50_us", s.p50},
                              {"p99_us", s.p99},
                              {"max_us", s.max},
                              {"writer_cpu_us_per_sample", s.writer_cpu},
                              {"reader_cpu_us_per_sample", s.reader_cpu}};
    std::printf("%s\n", j.dump().c_str());
  }
  // A plain variant that fell back to the transport measured something else: not a result.
  if (plain.rounds > 0 && !plain.data_sharing) {
    std::fprintf(stderr, "mocap-bench-zero-copy: data-sharing was not in use for the plain variant\n");
    return program::kExitRuntime;
  }
  return program::kExitOk;
}

}  // namespace mocap::bench::zero_copy
