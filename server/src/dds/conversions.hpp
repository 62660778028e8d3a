// SPDX-License-Identifier: MIT
// The only place where generated IDL types meet filters/server types (the clients use it too).
#pragma once

#include <string>

#include "ImuSample.h"
#include "SegmentState.h"
#include "ServerStatus.h"
#include "mocap/filters/imu_sample.hpp"
#include "mocap/server/filter_bank.hpp"

namespace mocap::server {

mocap::Vector3 to_wire(const Eigen::Vector3d& v);
mocap::Quaternion to_wire(const filters::Quat& q);
filters::ImuSample from_wire(const mocap::ImuSample& wire);
mocap::SegmentState to_wire(const SegmentEstimate& estimate);
/// The same into an existing SegmentState, names excepted: the daemon keeps one per segment with its
/// names set once, so a sample copies no string (no allocation for names of any length).
void fill_wire(mocap::SegmentState& out, const SegmentEstimate& estimate);
/// The counters of one segment's sensor; `rate_hz` is computed by the caller over its period.
mocap::SensorStatus to_wire(const SegmentConfig& segment, const IngestCheck& ingest, double rate_hz,
                            bool stale, bool calibrated);
mocap::CalibrationState to_wire(CalibrationPhase phase);

}  // namespace mocap::server
