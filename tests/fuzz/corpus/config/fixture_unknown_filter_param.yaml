# SPDX-License-Identifier: MIT
# Broken on purpose: a filter parameter that does not exist.
filter:
  type: two_stage_ekf
  gyro_nois: 0.01
skeleton:
  segments:
    - { name: pelvis, sensor: imu-01 }
