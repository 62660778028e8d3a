# SPDX-License-Identifier: MIT
# An actor's file, included by two_actors.yaml: upper_body.yaml's 11-segment actor with its own sensor ids
# (a2-imu-01 .. a2-imu-11).
skeleton:
  name: actor2
  segments:               # geometry as in full_body.yaml (docs/skeleton.md)
    - { name: pelvis,      sensor: a2-imu-01, parent: ~,           length: 0.10, direction: up, offset: [0, 0, 0.96] }
    - { name: sternum,     sensor: a2-imu-02, parent: pelvis,      length: 0.35 }
    - { name: head,        sensor: a2-imu-03, parent: sternum,     length: 0.22 }
    - { name: shoulder_l,  sensor: a2-imu-04, parent: sternum,     length: 0.17, direction: left,  offset: [0, 0, 0.315] }
    - { name: upper_arm_l, sensor: a2-imu-05, parent: shoulder_l,  length: 0.30, direction: down }
    - { name: forearm_l,   sensor: a2-imu-06, parent: upper_arm_l, length: 0.27 }
    - { name: hand_l,      sensor: a2-imu-07, parent: forearm_l,   length: 0.08 }
    - { name: shoulder_r,  sensor: a2-imu-08, parent: sternum,     length: 0.17, direction: right, offset: [0, 0, 0.315] }
    - { name: upper_arm_r, sensor: a2-imu-09, parent: shoulder_r,  length: 0.30, direction: down }
    - { name: forearm_r,   sensor: a2-imu-10, parent: upper_arm_r, length: 0.27 }
    - { name: hand_r,      sensor: a2-imu-11, parent: forearm_r,   length: 0.08 }
calibration:              # no knees: after the pose, bend the elbows
  hinges: { forearm_l: [0, -1, 0], forearm_r: [0, -1, 0] }
