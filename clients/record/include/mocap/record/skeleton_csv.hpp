// SPDX-License-Identifier: MIT
// The CSV of one actor's skeleton frames: one row per frame received, at the frame's instant. Columns
// (units in docs/recording.md): frame, stamp_ns, t, then for every segment in configuration order
// <segment>.qw/.qx/.qy/.qz (orientation segment → F), .roll/.pitch/.yaw (its ZYX Euler angles, deg),
// .joint_qw ... .joint_qz (parent → segment), .joint_roll/.joint_pitch/.joint_yaw (deg), .x/.y/.z (origin,
// F, m), .end_x/.end_y/.end_z (bone end, F, m), .calibrated (0/1), .health (initialising|ok|stale).
// Numbers are the shortest text that reads back as the same double.
#pragma once

#include <string>

#include "SegmentState.h"  // SkeletonFrame
#include "mocap/server/config.hpp"

namespace mocap::record {

/// The header line (with its newline) for `skeleton`'s segments.
[[nodiscard]] std::string skeleton_csv_header(const server::SkeletonConfig& skeleton);
/// One row (with its newline); `frame`'s segments must be those of the header, in its order.
[[nodiscard]] std::string skeleton_csv_row(const mocap::SkeletonFrame& frame);

}  // namespace mocap::record
