skeleton: &s
  segments:
    - *s
