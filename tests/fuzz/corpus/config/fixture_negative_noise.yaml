# SPDX-License-Identifier: MIT
# Broken on purpose: a noise density cannot be negative (segment override).
filter: { type: two_stage_ekf }
skeleton:
  segments:
    - name: pelvis
      sensor: imu-01
      filter:
        gyro_noise: -0.01
