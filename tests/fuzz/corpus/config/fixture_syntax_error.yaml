# SPDX-License-Identifier: MIT
# Broken on purpose: an unclosed flow mapping.
dds: { domain: 3
skeleton:
  segments:
    - { name: pelvis, sensor: imu-01 }
