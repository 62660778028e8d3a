skeleton:
  segments:
    - { name: a, sensor: s }
