# SPDX-License-Identifier: MIT
# A 17-segment actor, one IMU per segment (sensor ids imu-01 .. imu-17); the names are mocap-sim's actor
# (docs/simulator.md). Keys: config/README.md.
server: { name: mocapd, skeleton_rate_hz: 60, status_period_s: 1.0, stale_after_s: 0.5 }
dds:
  domain: 0
  transport: shm          # same host; use udp (loopback whitelist) or discovery_server to leave it
topics:                   # live sensors: newest sample wins, nothing is retransmitted
  imu:      { reliability: best_effort, history: keep_last, depth: 100 }
  segment:  { reliability: best_effort, history: keep_last, depth: 1 }
  skeleton: { reliability: reliable, history: keep_last, depth: 1, durability: transient_local }
  status:   { reliability: reliable, history: keep_last, depth: 1, durability: transient_local }
earth_frame: enu
filter: { type: robust_two_stage_ekf }
skeleton:
  name: actor1
  segments:
    - { name: pelvis,      sensor: imu-01, parent: ~,           length: 0.10 }
    - { name: sternum,     sensor: imu-02, parent: pelvis,      length: 0.35 }
    - { name: head,        sensor: imu-03, parent: sternum,     length: 0.22 }
    - { name: shoulder_l,  sensor: imu-04, parent: sternum,     length: 0.17 }
    - { name: upper_arm_l, sensor: imu-05, parent: shoulder_l,  length: 0.30 }
    - { name: forearm_l,   sensor: imu-06, parent: upper_arm_l, length: 0.27 }
    - { name: hand_l,      sensor: imu-07, parent: forearm_l,   length: 0.08 }
    - { name: shoulder_r,  sensor: imu-08, parent: sternum,     length: 0.17 }
    - { name: upper_arm_r, sensor: imu-09, parent: shoulder_r,  length: 0.30 }
    - { name: forearm_r,   sensor: imu-10, parent: upper_arm_r, length: 0.27 }
    - { name: hand_r,      sensor: imu-11, parent: forearm_r,   length: 0.08 }
    - { name: thigh_l,     sensor: imu-12, parent: pelvis,      length: 0.45 }
    - { name: shank_l,     sensor: imu-13, parent: thigh_l,     length: 0.43 }
    - { name: foot_l,      sensor: imu-14, parent: shank_l,     length: 0.20, filter: { accel_filter_tau: 1.5 } }
    - { name: thigh_r,     sensor: imu-15, parent: pelvis,      length: 0.45 }
    - { name: shank_r,     sensor: imu-16, parent: thigh_r,     length: 0.43 }
    - { name: foot_r,      sensor: imu-17, parent: shank_r,     length: 0.20, filter: { accel_filter_tau: 1.5 } }
