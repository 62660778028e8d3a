pose: tpose
heading_deg: 1e-300
mountings:
  imu-01: [1, 1, 0, 0]
  imu-02: [1, 0, 0]
  imu-03: [1, zero, 0, 0]
  imu-01: [0, 0, 0, 1]
[x]: 1
