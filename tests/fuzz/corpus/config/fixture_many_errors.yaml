# SPDX-License-Identifier: MIT
# Broken on purpose, four times: every error must be reported, not just the first.
dds:
  transport: carrier_pigeon
ingest:
  gyro_max: -1
skeleton:
  segments:
    - { name: pelvis, sensor: imu-01, length: -0.1 }
    - { name: pelvis, sensor: imu-02 }
