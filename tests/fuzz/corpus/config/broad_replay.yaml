# SPDX-License-Identifier: MIT
# Replaying BROAD trials (mocap-replay --sensor broad TRIAL.csv): nothing may be lost, so imu and
# segment are reliable keep_all with a short heartbeat and a window below the SHM port queue (~400).
# The filter has its defaults, the same as `mocap-eval --filter robust_two_stage_ekf` without --set.
server: { name: mocapd-replay, skeleton_rate_hz: 30, status_period_s: 0.5, stale_after_s: 1.0 }
dds:
  domain: 0
  transport: shm
topics:
  imu:      { reliability: reliable, history: keep_all, depth: 200, heartbeat_ms: 2, max_blocking_ms: 5000 }
  segment:  { reliability: reliable, history: keep_all, depth: 200, heartbeat_ms: 2, max_blocking_ms: 5000 }
  skeleton: { reliability: reliable, history: keep_last, depth: 1, durability: transient_local }
  status:   { reliability: reliable, history: keep_last, depth: 1, durability: transient_local }
ingest: { gyro_max: 40.0, accel_max: 200.0, dt_max_s: 0.5 }
earth_frame: enu
filter: { type: robust_two_stage_ekf }
skeleton:
  name: broad
  segments:
    - { name: imu, sensor: broad, parent: ~, length: 0.0 }
    - { name: imu2, sensor: broad2, parent: ~, length: 0.0 }
