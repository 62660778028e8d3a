# SPDX-License-Identifier: MIT
# One segment on one IMU: for bring-up of a new sensor.
server: { name: mocapd-single }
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
  name: bench
  segments:
    - { name: sensor, sensor: imu-01, parent: ~, length: 0.0 }
