// SPDX-License-Identifier: MIT
// mocap-replay: publishes recorded trials (CSV read by column name: the BROAD layout and other common ones,
// docs/recording.md) as ImuSample, one sensor id per file, merged in time order, at the recorded pace (from
// the earliest sample), a multiple of it, or as fast as reliable delivery allows; with --batch, in ImuBatch
// messages of that many samples each.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "latency_probe.hpp"
#include "mocap/clients/dds_client.hpp"
#include "mocap/clients/imu_publisher.hpp"
#include "mocap/clients/trial_csv.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/dds/write.hpp"
#include "mocap/wire/wire.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using mocap::clients::LatencyStats;

namespace program = mocap::program;

struct Source {
  std::string sensor_id;
  std::string file;
  mocap::clients::Trial trial;
  std::size_t next = 0;
};

/// The source whose next row comes first in time, or nullptr when all are done.
Source* next_source(std::vector<Source>& sources) {
  Source* best = nullptr;
  for (auto& s : sources) {
    if (s.next >= s.trial.rows.size()) continue;
    if (best == nullptr || s.trial.rows[s.next].t < best->trial.rows[best->next].t) best = &s;
  }
  return best;
}

/// One line on stderr, rewritten in place, only when stderr is a terminal (logs stay clean).
class Progress {
 public:
  Progress(std::string label, std::uint64_t total)
      : label_(std::move(label)), total_(total), enabled_(isatty(STDERR_FILENO) == 1) {}
  ~Progress() {
    if (enabled_ && shown_) std::fputs("\r\033[K", stderr);
  }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void update(std::uint64_t done, Clock::time_point start) {
    if (!enabled_) return;
    const auto now = Clock::now();
    if (shown_ && now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    shown_ = true;
    std::fprintf(stderr, "\r\033[K%s: %llu / %llu samples (%.0f %%), %.1f s", label_.c_str(),
                 static_cast<unsigned long long>(done), static_cast<unsigned long long>(total_),
                 100.0 * static_cast<double>(done) / static_cast<double>(total_),
                 std::chrono::duration<double>(now - start).count());
  }

 private:
  std::string label_;
  std::uint64_t total_;
  bool enabled_;
  bool shown_ = false;
  Clock::time_point last_;
};

struct Options {
  double speed = 1.0;  ///< factor on the recorded pace; 0 = max
  int wait_readers = 1;
  double timeout_s = 10.0;
  [[nodiscard]] std::chrono::milliseconds timeout() const {
    return std::chrono::milliseconds(std::llround(timeout_s * 1000.0));
  }
  bool latency = false;
  std::size_t batch = 0;  ///< samples per ImuBatch; 0 = one ImuSample per message
};

struct PassResult {
  int exit_code = 0;
  std::vector<std::uint64_t> sent;  ///< per source
  double send_s = 0.0;              ///< first write to last write
  double wall_s = 0.0;              ///< first write to every sample acknowledged
  bool interrupted = false;
  std::optional<LatencyStats> latency;
};

/// Replays every source once on `domain`: waits for the readers (mocapd, or mocap-relay for a baseline),
/// sends, waits for the acknowledgements and, with --latency, for the SegmentStates.
PassResult replay_pass(std::vector<Source>& sources, int domain, const mocap::server::ServerConfig& config,
                       const Options& options, const std::string& label) {
  PassResult result;
  result.sent.assign(sources.size(), 0);
  mocap::dds::Participant participant(domain, config.transport, "mocap-replay");
  mocap::clients::ImuPublisher publisher(participant,
                                         options.batch > 0 ? config.topics.imu_batch : config.topics.imu,
                                         "mocap-replay", options.batch);
  auto& writer = publisher.writer();
  if (!mocap::dds::wait_for_readers(writer, options.wait_readers, options.timeout())) {
    spdlog::error("{}: no {} reader(s) of {} on domain {} within {} s", label, options.wait_readers,
                  publisher.topic(), domain, options.timeout_s);
    result.exit_code = program::kExitTimeout;
    return result;
  }
  std::optional<mocap::clients::LatencyProbe> probe;
  if (options.latency) {
    probe.emplace(participant, config.topics.segment);
    if (!probe->wait_matched(options.timeout())) {
      spdlog::error("{}: no writer of {} on domain {} within {} s", label, mocap::dds::kSegmentTopic, domain,
                    options.timeout_s);
      result.exit_code = program::kExitTimeout;
      return result;
    }
  }
  std::uint64_t total = 0;
  for (auto& s : sources) {
    s.next = 0;
    total += s.trial.rows.size();
  }
  Progress progress(label, total);
  // Paced from the earliest sample: files may carry clock times (e.g. ns since boot), not 0-based ones.
  double t_first = 0.0;
  if (const Source* first = next_source(sources)) t_first = first->trial.rows.front().t;
  const auto start = Clock::now();
  std::uint64_t done = 0;
  std::vector<std::uint32_t> seq(sources.size(), 0);
  const auto give_up = [&] {
    spdlog::error("{}: {} write attempts failed at sample {}: the readers do not keep up", label,
                  mocap::dds::kWriteAttempts, done);
    result.exit_code = program::kExitIncomplete;
    return result;
  };
  while (Source* s = next_source(sources)) {
    if (program::stop_requested()) {
      result.interrupted = true;
      break;
    }
    const auto index = static_cast<std::size_t>(s - sources.data());
    const auto& row = s->trial.rows[s->next++];
    if (options.speed > 0.0) {
      std::this_thread::sleep_until(start +
                                    std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>((row.t - t_first) / options.speed)));
    }
    auto wire = mocap::server::to_wire(s->sensor_id, seq[index]++, row.sample);
    if (probe) probe->sending(s->sensor_id, wire.stamp_ns());
    const auto written = publisher.send(std::move(wire));
    if (written == mocap::dds::WriteResult::kStopped) {
      result.interrupted = true;
      break;
    }
    if (written == mocap::dds::WriteResult::kGaveUp) return give_up();
    ++result.sent[index];  // with --batch: once in the batch, which the next send or the flush writes
    progress.update(++done, start);
  }
  // The last, partial batch is written after a stop signal too: its samples were counted as sent.
  const auto flushed = publisher.flush();
  if (flushed == mocap::dds::WriteResult::kStopped) result.interrupted = true;
  if (flushed == mocap::dds::WriteResult::kGaveUp) return give_up();
  result.send_s = std::chrono::duration<double>(Clock::now() - start).count();
  const auto acked = writer.wait_for_acknowledgments(eprosima::fastrtps::Duration_t(options.timeout_s));
  result.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  if (acked != ReturnCode_t::RETCODE_OK) {
    spdlog::error("{}: not every sample was acknowledged within {} s", label, options.timeout_s);
    result.exit_code = program::kExitIncomplete;
  }
  if (probe) result.latency = probe->summary(options.timeout());
  return result;
}

void print_report(const std::vector<Source>& sources, const PassResult& r, const std::string& label) {
  std::uint64_t total = 0;
  for (std::size_t i = 0; i < sources.size(); ++i) {
    std::printf("%s: sensor %s: %llu samples from %s\n", label.c_str(), sources[i].sensor_id.c_str(),
                static_cast<unsigned long long>(r.sent[i]), sources[i].file.c_str());
    total += r.sent[i];
  }
  std::printf("%s: sent %llu samples in %.3f s (%.0f samples/s), all acknowledged after %.3f s%s\n",
              label.c_str(), static_cast<unsigned long long>(total), r.send_s,
              r.send_s > 0 ? static_cast<double>(total) / r.send_s : 0.0, r.wall_s,
              r.interrupted ? " (interrupted by a signal)" : "");
}

void print_latency_row(const char* what, const LatencyStats& s) {
  std::printf("%-26s %8zu %8zu %9.0f %9.0f %9.0f %9.0f\n", what, s.sent, s.received, s.p50_us, s.p90_us,
              s.p99_us, s.max_us);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "mocap-replay: publish recorded IMU trials (CSV, columns by name) on mocap/imu, or with --batch on "
      "mocap/imu_batch"};
  program::add_conventions(
      app, "mocap-replay",
      "Exits 0 once every sample was sent and acknowledged (or after SIGINT/SIGTERM/SIGHUP, which stop "
      "sending and wait for the acknowledgements); 4 when no reader (or, with --latency, no SegmentState "
      "writer) matched within --timeout; 5 when writes kept failing or not every sample was acknowledged.");
  mocap::clients::DdsOptions dds_options;
  dds_options.add_to(app);
  std::vector<std::string> sensors;
  std::vector<std::string> files;
  Options options;
  std::optional<int> baseline_domain;
  app.add_option("-s,--sensor", sensors, "sensor_id for each file, in order (repeat: one per file)")
      ->required()
      ->allow_extra_args(false);
  app.add_option(
         "files", files,
         "trial CSV files, one IMU each: a header naming the columns (t/time/timestamp, gyr_x/gyro_x/gx, "
         "acc_x/accel_x/ax, mag_x/mx, ...; others ignored)")
      ->required();
  std::string units_text;
  app.add_option(
      "--units", units_text,
      "units of columns whose header states none, comma-separated: s|ms|us|ns, rad/s|deg/s, m/s2|g, "
      "uT|au (the magnetometer is read as it is) (default: s,rad/s,m/s2, the BROAD units)");
  mocap::clients::add_speed_option(app, options.speed);
  app.add_option("--wait-readers", options.wait_readers, "wait for this many matched readers before sending")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--timeout", options.timeout_s,
                 "seconds to wait for the readers, and for the acknowledgements at the end")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  auto* latency = app.add_flag("--latency", options.latency,
                               "also subscribe to mocap/segment and report write -> SegmentState latency");
  auto* baseline_option =
      app.add_option(
             "--baseline-domain", baseline_domain,
             "with --latency: first replay on this domain, where mocap-relay echoes each sample as a "
             "SegmentState (raw Fast DDS round trip, same QoS and transport), then on --domain through "
             "mocapd, and print both side by side")
          ->check(CLI::Range(0, 232))
          ->needs(latency);
  // mocap-relay echoes mocap/imu only, so a batched replay has no baseline.
  app.add_option("--batch", options.batch,
                 "publish ImuBatch messages of this many samples (1 to 256, in the same order and pace) on "
                 "mocap/imu_batch instead of one ImuSample per message on mocap/imu")
      ->check(CLI::Range(std::size_t{1}, std::size_t{mocap::BATCH_LENGTH}))
      ->excludes(baseline_option);
  if (const auto rc = program::parse_command_line(app, argc, argv)) return *rc;
  mocap::clients::TrialUnits units;
  try {
    if (!units_text.empty()) units = mocap::clients::parse_trial_units(units_text);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "mocap-replay: --units: %s\n", e.what());
    return program::kExitUsage;
  }
  if (sensors.size() != files.size()) {
    std::fprintf(stderr, "mocap-replay: %zu --sensor ids for %zu files: give one id per file\n",
                 sensors.size(), files.size());
    return program::kExitUsage;
  }
  spdlog::set_default_logger(spdlog::stderr_color_mt("mocap-replay"));
  program::install_stop_signals();
  return mocap::clients::run_client("mocap-replay", [&] {
    const auto config = dds_options.load();
    const auto& imu = options.batch > 0 ? config.topics.imu_batch : config.topics.imu;
    if (options.speed == 0.0 && (imu.reliability != mocap::dds::Reliability::kReliable ||
                                 imu.history != mocap::dds::History::kKeepAll)) {
      spdlog::error(
          "--speed max needs reliable keep_all on topics.{}, or samples are lost "
          "(config/broad_replay.yaml has it)",
          options.batch > 0 ? "imu_batch" : "imu");
      return program::kExitConfig;
    }
    std::vector<Source> sources;
    for (std::size_t i = 0; i < files.size(); ++i) {
      try {
        sources.push_back({sensors[i], files[i], mocap::clients::read_trial_csv(files[i], units), 0});
      } catch (const mocap::clients::CsvError& e) {
        std::fprintf(stderr, "mocap-replay: %s\n", e.what());
        return program::kExitConfig;
      }
    }
    std::optional<PassResult> baseline;
    if (baseline_domain) {
      baseline = replay_pass(sources, *baseline_domain, config, options, "baseline");
      if (baseline->exit_code != 0) return baseline->exit_code;
      print_report(sources, *baseline, "baseline");
      if (baseline->interrupted) return program::kExitOk;
    }
    const auto result = replay_pass(sources, config.domain, config, options, "mocapd");
    if (result.exit_code == program::kExitTimeout) return result.exit_code;
    print_report(sources, result, "mocapd");
    if (result.latency) {
      std::printf("%-26s %8s %8s %9s %9s %9s %9s\n", "latency (us)", "sent", "replies", "p50", "p90", "p99",
                  "max");
      if (baseline) print_latency_row("raw DDS (mocap-relay)", *baseline->latency);
      print_latency_row("mocapd", *result.latency);
    }
    return result.exit_code;
  });
}
