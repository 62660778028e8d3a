# SPDX-License-Identifier: MIT
# Broken on purpose: a and b are each other's parent.
skeleton:
  segments:
    - { name: root, sensor: imu-01 }
    - name: a
      sensor: imu-02
      parent: b
    - name: b
      sensor: imu-03
      parent: a
