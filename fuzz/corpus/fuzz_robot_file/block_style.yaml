units:
  length: m
  angle: rad
joints:
  - type: revolute
    a: 0
    alpha: 0
    d: 0
    theta: 0
  - type: revolute
    a: 0.5
    alpha: 0
    d: 0
    theta: 0
    limits:
      - -1
      - 1
