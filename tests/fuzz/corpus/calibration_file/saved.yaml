# mocapd pose calibration
pose: "npose"
heading_deg: -141.57
mountings:
  "imu-01": [1, 0, 0, 0]
  "left \"wrist\"": [0.5, 0.5, 0.5, 0.5]
  "line\x0abreak": [0, 1, 0, 0]
