# SPDX-License-Identifier: MIT
# Upper body only: pelvis, spine, head and both arms (11 segments).
server: { name: mocapd-upper }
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
  name: upper1
  segments:
    - { name: pelvis,      sensor: imu-01, parent: ~,           length: 0.10 }
    - { name: spine,       sensor: imu-02, parent: pelvis,      length: 0.20 }
    - { name: chest,       sensor: imu-03, parent: spine,       length: 0.20 }
    - { name: neck,        sensor: imu-04, parent: chest,       length: 0.10 }
    - { name: head,        sensor: imu-05, parent: neck,        length: 0.15 }
    - { name: upper_arm_l, sensor: imu-06, parent: chest,       length: 0.30 }
    - { name: forearm_l,   sensor: imu-07, parent: upper_arm_l, length: 0.27 }
    - { name: hand_l,      sensor: imu-08, parent: forearm_l,   length: 0.08 }
    - { name: upper_arm_r, sensor: imu-09, parent: chest,       length: 0.30 }
    - { name: forearm_r,   sensor: imu-10, parent: upper_arm_r, length: 0.27 }
    - { name: hand_r,      sensor: imu-11, parent: forearm_r,   length: 0.08 }
