calibration:
  poses: { p: { a: [0, 90, 0] } }
  hinges: { b: [0, 1, 0], a: left }
  pose: p
  hold_s: 2
  timeout_s: 1
skeleton:
  segments:
    - { name: a, sensor: s }
    - { name: b, sensor: t, parent: a }
