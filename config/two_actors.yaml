# SPDX-License-Identifier: MIT
# Two actors in one daemon, each from its own file: a full body (actor1) and an upper body (actor2).
# Each has its own sensors, calibration file, calibration state and heading reset; `mocap-sim --actor NAME`
# plays one of them. Keys: config/README.md, "Several actors".
server: { name: mocapd, skeleton_rate_hz: 60, status_period_s: 1.0, stale_after_s: 0.5 }
# server.workers: not set, so 2 for two actors: each actor's filters on a worker thread of its own
# (docs/daemon.md, "Threads"); 0 filters both on the ingest thread.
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
actors:
  - include: actors/actor1.yaml
  - include: actors/actor2.yaml
