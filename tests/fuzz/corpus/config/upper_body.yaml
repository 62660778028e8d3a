# SPDX-License-Identifier: MIT
# Upper body only: pelvis, sternum, head, both shoulders and arms (11 segments).
server: { name: mocapd-upper }
dds:
  domain: 0
  transport: shm          # same host; use udp (loopback whitelist) or discovery_server to leave it
topics:                   # live sensors: newest sample wins, nothing is retransmitted
  imu:      { reliability: best_effort, history: keep_last, depth: 8 }
  segment:  { reliability: best_effort, history: keep_last, depth: 1 }
  skeleton: { reliability: reliable, history: keep_last, depth: 1, durability: transient_local }
  status:   { reliability: reliable, history: keep_last, depth: 1, durability: transient_local }
earth_frame: enu
filter: { type: robust_two_stage_ekf }
skeleton:
  name: upper1
  segments:               # geometry as in full_body.yaml (docs/skeleton.md)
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
calibration:              # no knees: after the pose, bend the elbows
  hinges: { forearm_l: [0, -1, 0], forearm_r: [0, -1, 0] }
