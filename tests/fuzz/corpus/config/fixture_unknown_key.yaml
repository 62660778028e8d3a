# SPDX-License-Identifier: MIT
# Broken on purpose: a misspelt QoS key.
topics:
  imu: { reliabilty: reliable }
skeleton:
  segments:
    - { name: pelvis, sensor: imu-01 }
