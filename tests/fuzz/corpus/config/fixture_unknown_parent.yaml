# SPDX-License-Identifier: MIT
# Broken on purpose: the parent of thigh_l does not exist.
skeleton:
  segments:
    - { name: pelvis, sensor: imu-01 }
    - { name: thigh_l, sensor: imu-02, parent: hips }
