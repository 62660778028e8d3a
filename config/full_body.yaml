# SPDX-License-Identifier: MIT
# A 17-segment actor, one IMU per segment (sensor ids imu-01 .. imu-17); the names are mocap-sim's actor
# (docs/simulator.md). Keys: config/README.md.
server: { name: mocapd, skeleton_rate_hz: 60, status_period_s: 1.0, stale_after_s: 0.5 }
dds:
  domain: 0
  transport: shm          # same host; use udp (loopback whitelist) or discovery_server to leave it
topics:                   # live sensors: newest sample wins, nothing is retransmitted
  imu:      { reliability: best_effort, history: keep_last, depth: 8 }
  imu_batch: { reliability: best_effort, history: keep_last, depth: 32 }   # one batch per hub and tick
  segment:  { reliability: best_effort, history: keep_last, depth: 1 }
  skeleton: { reliability: reliable, history: keep_last, depth: 1, durability: transient_local }
  status:   { reliability: reliable, history: keep_last, depth: 1, durability: transient_local }
earth_frame: enu
filter: { type: robust_two_stage_ekf }
skeleton:
  name: actor1
  floor: false            # true: shift every frame so the lowest bone point is at z = 0
  # Segment frames are the body frame in the N-pose: x forward, y left, z up (docs/skeleton.md). A bone
  # runs `length` m along `direction` from the segment's origin, which sits at `offset` in the parent's
  # frame; both default to continuing the parent (the root: origin at `offset` in the skeleton frame).
  segments:
    - { name: pelvis,      sensor: imu-01, parent: ~,           length: 0.10, direction: up, offset: [0, 0, 0.96] }
    - { name: sternum,     sensor: imu-02, parent: pelvis,      length: 0.35 }
    - { name: head,        sensor: imu-03, parent: sternum,     length: 0.22 }
    - { name: shoulder_l,  sensor: imu-04, parent: sternum,     length: 0.17, direction: left,  offset: [0, 0, 0.315] }
    - { name: upper_arm_l, sensor: imu-05, parent: shoulder_l,  length: 0.30, direction: down }
    - { name: forearm_l,   sensor: imu-06, parent: upper_arm_l, length: 0.27 }
    - { name: hand_l,      sensor: imu-07, parent: forearm_l,   length: 0.08 }
    - { name: shoulder_r,  sensor: imu-08, parent: sternum,     length: 0.17, direction: right, offset: [0, 0, 0.315] }
    - { name: upper_arm_r, sensor: imu-09, parent: shoulder_r,  length: 0.30, direction: down }
    - { name: forearm_r,   sensor: imu-10, parent: upper_arm_r, length: 0.27 }
    - { name: hand_r,      sensor: imu-11, parent: forearm_r,   length: 0.08 }
    - { name: thigh_l,     sensor: imu-12, parent: pelvis,      length: 0.45, direction: down, offset: [0, 0.09, 0] }
    - { name: shank_l,     sensor: imu-13, parent: thigh_l,     length: 0.43 }
    - { name: foot_l,      sensor: imu-14, parent: shank_l,     length: 0.20, direction: forward, filter: { accel_filter_tau: 1.5 } }
    - { name: thigh_r,     sensor: imu-15, parent: pelvis,      length: 0.45, direction: down, offset: [0, -0.09, 0] }
    - { name: shank_r,     sensor: imu-16, parent: thigh_r,     length: 0.43 }
    - { name: foot_r,      sensor: imu-17, parent: shank_r,     length: 0.20, direction: forward, filter: { accel_filter_tau: 1.5 } }
calibration:              # docs/skeleton.md; `mocap-command calibrate` starts one
  pose: npose             # standing, arms at the sides, palms in; or tpose below
  hold_s: 1.0
  still_deg: 3.0
  bend_deg: 20.0
  timeout_s: 30.0
  poses:                  # segment orientation in the body frame while in the pose: [roll, pitch, yaw] deg
    tpose: { upper_arm_l: [90, 0, 0], forearm_l: [90, 0, 0], hand_l: [90, 0, 0],
             upper_arm_r: [-90, 0, 0], forearm_r: [-90, 0, 0], hand_r: [-90, 0, 0] }
  hinges:                 # joints that flex one way: their flexion axis (parent frame) tells forward
    shank_l: [0, 1, 0]    # knee: the shank swings back
    shank_r: [0, 1, 0]
    forearm_l: [0, -1, 0] # elbow: the forearm swings forward
    forearm_r: [0, -1, 0]
