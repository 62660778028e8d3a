# SPDX-License-Identifier: MIT
# Two foot-mounted IMUs and no body: pedestrian dead reckoning (docs/root_motion.md, "Foot-only mode"). The
# sensor ids are mocap-sim's feet (imu-14, imu-17), so `mocap-sim --move stadium` walks it. Keys:
# config/README.md.
server: { name: mocapd-feet, skeleton_rate_hz: 60, status_period_s: 1.0, stale_after_s: 0.5 }
dds:
  domain: 0
  transport: shm          # same host; use udp (loopback whitelist) or discovery_server to leave it
topics:                   # live sensors: newest sample wins, nothing is retransmitted
  imu:      { reliability: best_effort, history: keep_last, depth: 8 }
  imu_batch: { reliability: best_effort, history: keep_last, depth: 32 }
  segment:  { reliability: best_effort, history: keep_last, depth: 1 }
  skeleton: { reliability: reliable, history: keep_last, depth: 1, durability: transient_local }
  status:   { reliability: reliable, history: keep_last, depth: 1, durability: transient_local }
earth_frame: enu
# Alone, the feet carry the path's heading, so their tilt must hold through every turn: the accelerometer
# corrects it only while a foot stands (raw, within 0.5 m/s² of g, below 0.5 rad/s) and each stance of
# 0.1 s measures the gyro bias. full_body.yaml's feet keep the low-pass instead: in the loop's walking on the
# spot they seldom stand still long enough, and the gated tilt drifts there (docs/root_motion.md).
filter:
  type: robust_two_stage_ekf
  accel_filter_tau: 0
  accel_gate: 0.5
  accel_gate_rate: 0.5
  rest_time: 0.1
  rest_filter_tau: 0.05
skeleton:
  name: walker
  foot_left: foot_l
  foot_right: foot_r
  segments:
    - { name: foot_l, sensor: imu-14, parent: ~, length: 0.20, direction: forward, offset: [0, 0.09, 0.08] }
    - { name: foot_r, sensor: imu-17, parent: ~, length: 0.20, direction: forward, offset: [0, -0.09, 0.08] }
