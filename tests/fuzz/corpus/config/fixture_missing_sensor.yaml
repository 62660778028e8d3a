# SPDX-License-Identifier: MIT
# Broken on purpose: the second segment has no sensor.
skeleton:
  segments:
    - { name: pelvis, sensor: imu-01 }
    - name: chest
      parent: pelvis
