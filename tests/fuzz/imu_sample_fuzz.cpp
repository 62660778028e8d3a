// SPDX-License-Identifier: MIT
// libFuzzer: arbitrary bytes as a serialized mocap/imu payload, through everything mocapd does with one:
// the content filter's sensor_id_of and name_problem (and escaped, for the log), ImuSamplePubSubType's
// deserialize, IngestCheck::check, and FilterBank::push on a small configuration, between samples of a
// sensor in good health. Must hold:
// - the filter's id and the deserialised one agree whenever both are read (a sample is never let through
//   under one id and processed under another);
// - what mocapd's SensorFilter passes (as Fast DDS runs it, made for the participant's DecodableType)
//   decodes whole;
// - what escaped() makes of an id is valid UTF-8 without control characters;
// - no clock fault locks a sensor out: after the fuzzed sample, kResyncRun + 1 consistent samples of that
//   sensor end accepted;
// - every estimate stays a finite unit quaternion.
#include <utf8.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <limits>
#include <string>

#include "ImuSamplePubSubTypes.h"
#include "dds/sensor_filter.hpp"
#include "fuzz_checks.hpp"
#include "mocap/dds/decodable_type.hpp"
#include "mocap/server/config.hpp"
#include "mocap/server/filter_bank.hpp"
#include "mocap/server/ingest.hpp"
#include "mocap/text/names.hpp"
#include "mocap/wire/wire.hpp"

namespace {

using mocap::fuzz::require;
namespace srv = mocap::server;

constexpr std::int64_t kStepNs = 10'000'000;  // 100 Hz

const srv::ServerConfig& small_config() {
  static const srv::ServerConfig config = srv::load_config_text(R"(skeleton:
  segments:
    - { name: pelvis, sensor: imu-01 }
    - { name: thigh_l, sensor: imu-02, parent: pelvis, length: 0.45, direction: down }
)",
                                                                "fuzz.yaml");
  return config;
}

mocap::filters::ImuSample at_rest(std::int64_t stamp_ns) {
  mocap::filters::ImuSample s;
  s.stamp_ns = stamp_ns;
  s.gyr_S = Eigen::Vector3d(0.001, 0.0, 0.0);
  s.acc_S = Eigen::Vector3d(0.0, 0.0, 9.81);
  s.mag_S = Eigen::Vector3d(20.0, 0.0, -40.0);
  return s;
}

void require_estimates_finite(const srv::FilterBank& bank, std::int64_t now_ns) {
  for (std::size_t i = 0; i < bank.size(); ++i) {
    const auto q = bank.estimate(i, now_ns).q_SegToF;
    require(q.allFinite() && std::abs(q.norm() - 1.0) < 1e-6,
            "an estimate that is not a finite unit quaternion");
  }
}

/// mocapd's content filter on mocap/imu for small_config()'s sensors.
const srv::SensorFilter& sensor_filter() {
  static mocap::dds::DecodableType<mocap::ImuSamplePubSubType> type;
  static srv::UnknownSensors unknown;
  static srv::SensorFilter filter({"imu-01", "imu-02"}, unknown);
  static const bool created = [] {
    eprosima::fastdds::dds::IContentFilter* instance = nullptr;
    const eprosima::fastdds::dds::LoanableSequence<const char*> no_parameters;
    return filter.create_content_filter(srv::SensorFilter::kClassName, type.getName(), &type, "",
                                        no_parameters,
                                        instance) == srv::SensorFilter::ReturnCode_t::RETCODE_OK;
  }();
  require(created, "the filter refused its type");
  return filter;
}

void require_printable(const std::string& text) {
  require(utf8::is_valid(text.begin(), text.end()), "escaped() made invalid UTF-8");
  for (const char c : text)
    require(static_cast<unsigned char>(c) >= 0x20 && c != 0x7f, "escaped() left a control character");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The content filter's view, on the raw bytes.
  const auto filter_id = srv::sensor_id_of(data, size);
  if (filter_id) {
    const auto problem = mocap::text::name_problem(*filter_id, mocap::NAME_LENGTH);
    require(!problem || !problem->empty(), "an empty problem");
    require_printable(mocap::text::escaped(*filter_id));
    require_printable(mocap::text::escaped(*filter_id, 80));
  }

  // mocapd's reader never sees what the filter refuses. It must refuse what the type support would throw
  // on: fastddsgen 2.3's deserialize() catches only NotEnoughMemoryException, and an encapsulation other
  // than XCDR1 throws BadParamException (corpus/imu_sample/regression_foreign_encapsulation.bin).
  if (!filter_id) return 0;

  // The reader's view: Fast DDS hands the payload to the type support.
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  mocap::ImuSamplePubSubType type;
  mocap::ImuSample wire;
  const bool passed = sensor_filter().evaluate(payload, {}, {});
  const bool decoded = type.deserialize(&payload, &wire);
  require(!passed || decoded, "the content filter passed a payload that does not decode");
  if (!decoded) return 0;
  const std::string_view id = srv::view(wire.sensor_id());
  if (!mocap::text::name_problem(*filter_id, mocap::NAME_LENGTH)) {
    require(id == *filter_id, "the content filter and the reader read different sensor ids");
  }
  mocap::filters::ImuSample sample = srv::from_wire(wire);

  // A fresh sensor's checks: its first sample needs only finite, in-range readings.
  srv::IngestCheck first(small_config().ingest);
  const srv::Verdict verdict = first.check(wire.seq(), sample, 0);
  const bool finite = sample.gyr_S.allFinite() && sample.acc_S.allFinite();
  require(finite || verdict == srv::Verdict::kRejectedNonFinite,
          "a non-finite sample was not rejected as such");

  // The same sample, as one of a sensor's (or an unknown one's) between samples in good health.
  srv::FilterBank bank(small_config());
  const std::int64_t t0 = 1'000'000'000;
  std::int64_t now = 5'000'000'000;
  for (std::uint32_t k = 0; k < 10; ++k, now += kStepNs)
    bank.push("imu-01", k, at_rest(t0 + k * kStepNs), now);
  const auto fuzzed = bank.push(id, wire.seq(), srv::from_wire(wire), now);
  now += kStepNs;
  require(fuzzed.segment.has_value() == bank.has_sensor(id), "push routed a sample to the wrong segment");
  require_estimates_finite(bank, now);
  // Then kResyncRun + 1 consistent samples of that sensor, from its stamp on (or just before the end of
  // the stamp range): the last one must be accepted, whatever came before.
  const std::string follower = fuzzed.segment ? std::string(id) : "imu-01";
  const std::int64_t base =
      std::min(sample.stamp_ns, std::numeric_limits<std::int64_t>::max() - 100 * kStepNs);
  srv::Verdict last = srv::Verdict::kRejectedStampOrder;
  for (int k = 1; k <= srv::kResyncRun + 1; ++k, now += kStepNs) {
    last = bank.push(follower, wire.seq() + static_cast<std::uint32_t>(k), at_rest(base + k * kStepNs), now)
               .verdict;
  }
  require(srv::accepted(last), "a sensor was locked out by one sample");
  require_estimates_finite(bank, now);
  (void)bank.frame(now);
  return 0;
}
