# Puma 260, exactly as printed in the seed paper's Table I(a) (standard D-H, mm, deg).
# The paper prints no joint limits: every joint is continuous here.
name: puma260
source: "Seed paper, Table I(a)"
convention: standard
units: {length: mm, angle: deg}
joints:
  - {type: revolute, theta: 0, d: 0,     a: 0,     alpha: -90}
  - {type: revolute, theta: 0, d: 125.4, a: 203.2, alpha: 0}
  - {type: revolute, theta: 0, d: 0,     a: -7.9,  alpha: 90}
  - {type: revolute, theta: 0, d: 203.2, a: 0,     alpha: -90}
  - {type: revolute, theta: 0, d: 0,     a: 0,     alpha: 90}
  - {type: revolute, theta: 0, d: 63.5,  a: 0,     alpha: 0}
