# SPDX-License-Identifier: MIT
# Broken on purpose: no such filter.
filter:
  type: kalman9000
skeleton:
  segments:
    - { name: pelvis, sensor: imu-01 }
