// SPDX-License-Identifier: MIT
// One orientation filter per segment, routed by sensor id, behind that sensor's ingest checks.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mocap/filters/euler.hpp"
#include "mocap/filters/orientation_filter.hpp"
#include "mocap/server/config.hpp"
#include "mocap/server/ingest.hpp"

namespace mocap::server {

enum class Health { kInitialising, kOk, kStale };

/// What the server publishes about one segment.
struct SegmentEstimate {
  const SegmentConfig* segment = nullptr;
  std::int64_t stamp_ns = 0;  ///< stamp of the last accepted sample
  filters::Quat q_SegtoE{1.0, 0.0, 0.0, 0.0};
  filters::EulerZyx euler;
  filters::Quat q_joint{1.0, 0.0, 0.0, 0.0};  ///< parent frame → this segment; q_SegtoE for a root
  Health health = Health::kInitialising;
  std::uint64_t accepted = 0;
  std::uint64_t rejected = 0;
};

struct PushResult {
  std::optional<std::size_t> segment;  ///< nullopt: unknown sensor
  Verdict verdict = Verdict::kAccepted;
  bool first_unknown = false;  ///< the first sample of this unknown sensor id: log it once
};

class FilterBank {
 public:
  explicit FilterBank(const ServerConfig& config);

  /// Checks one sample of `sensor_id` and, if accepted, updates that segment's filter only.
  /// `now_ns` is the receiving clock (steady), used for staleness only.
  PushResult push(std::string_view sensor_id, std::uint32_t seq, filters::ImuSample sample,
                  std::int64_t now_ns);

  [[nodiscard]] std::size_t size() const { return segments_.size(); }
  /// The estimate of segment `index` (in config order, parents first) as of `now_ns`.
  [[nodiscard]] SegmentEstimate estimate(std::size_t index, std::int64_t now_ns) const;
  [[nodiscard]] const IngestCheck& ingest(std::size_t index) const { return segments_[index].check; }
  [[nodiscard]] const SegmentConfig& segment(std::size_t index) const { return *segments_[index].config; }

  [[nodiscard]] std::uint64_t unknown_sensor_samples() const { return unknown_samples_; }
  [[nodiscard]] const std::string& last_unknown_sensor() const { return last_unknown_; }

 private:
  struct Slot {
    const SegmentConfig* config;
    std::optional<std::size_t> parent;
    IngestCheck check;
    std::unique_ptr<filters::OrientationFilter> filter;
    std::int64_t last_stamp_ns = 0;
    std::int64_t last_receive_ns = 0;
  };

  [[nodiscard]] filters::Quat orientation(std::size_t index) const;

  std::vector<Slot> segments_;
  std::map<std::string, std::size_t, std::less<>> by_sensor_;
  std::map<std::string, std::uint64_t, std::less<>> unknown_;
  std::uint64_t unknown_samples_ = 0;
  std::string last_unknown_;
  std::int64_t stale_after_ns_;
};

}  // namespace mocap::server
