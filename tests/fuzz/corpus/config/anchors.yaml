filter: &f { type: madgwick, beta: 0.1 }
skeleton:
  segments:
    - { name: a, sensor: s1, filter: *f }
    - { name: b, sensor: s2, parent: a, filter: *f, direction: [1, 1e-3, -2] }
