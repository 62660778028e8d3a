# SPDX-License-Identifier: MIT
# Broken on purpose: two segments on one sensor.
skeleton:
  segments:
    - { name: pelvis, sensor: imu-01 }
    - { name: chest, sensor: imu-02, parent: pelvis }
    - { name: head, sensor: imu-02, parent: chest }
