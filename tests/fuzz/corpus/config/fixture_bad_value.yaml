# SPDX-License-Identifier: MIT
# Broken on purpose: the domain is not a number.
dds:
  domain: zero
skeleton:
  segments:
    - { name: pelvis, sensor: imu-01 }
