// SPDX-License-Identifier: MIT
// libFuzzer: load_config_text on arbitrary bytes. It must end in a configuration that keeps the
// documented ranges, or in ConfigErrors that are well formed; another exception, a crash, a sanitizer
// report, a hang or a memory blow-up is a bug.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <set>
#include <string>

#include "fuzz_checks.hpp"
#include "mocap/server/config.hpp"

namespace {

using mocap::fuzz::require;

bool within(double v, double min, double max) { return v >= min && v <= max; }

void check(const mocap::server::ServerConfig& c) {
  require(within(c.skeleton_rate_hz, 1, 1000), "skeleton_rate_hz out of range");
  require(within(c.status_period_s, 0.05, 3600), "status_period_s out of range");
  require(within(c.stale_after_s, 0.01, 3600), "stale_after_s out of range");
  require(c.domain >= 0 && c.domain <= 232, "domain out of range");
  for (const auto* q :
       {&c.topics.imu, &c.topics.segment, &c.topics.skeleton, &c.topics.status, &c.topics.command}) {
    require(q->depth >= 1 && q->depth <= 10'000 && q->max_instances >= 1 && q->max_instances <= 100'000,
            "QoS out of range");
  }
  require(c.ingest.dt_max_s > 0 && c.ingest.dt_max_s <= 60, "dt_max_s out of range");
  require(c.actors.front().calibration.timeout_s > c.actors.front().calibration.hold_s,
          "timeout_s not above hold_s");
  require(!c.actors.front().skeleton.segments.empty(), "a configuration without segments");
  std::set<std::string> earlier;
  for (const auto& s : c.actors.front().skeleton.segments) {
    require(s.parent.empty() || earlier.contains(s.parent), "a parent after its child");
    require(std::abs(s.direction.norm() - 1.0) < 1e-9, "a direction that is not a unit vector");
    require(s.offset.allFinite() && std::isfinite(s.length), "a non-finite offset or length");
    earlier.insert(s.name);
  }
  for (const auto& h : c.actors.front().calibration.hinges)
    require(std::abs(h.axis.norm() - 1.0) < 1e-9, "a hinge axis");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto config = mocap::server::load_config_text(text, "fuzz.yaml");
    check(config);
    (void)mocap::server::describe_config(config);
  } catch (const mocap::server::ConfigErrors& e) {
    mocap::fuzz::require_well_formed(e, "fuzz.yaml");
  }
  return 0;
}
