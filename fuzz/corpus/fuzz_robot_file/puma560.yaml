# Puma 560, exactly as printed in the seed paper's Table I(c) (standard D-H, mm, deg).
# The paper prints no joint limits. Unimation's published ranges are given for another choice of
# joint zeros and signs (e.g. Corke's model), so they do not carry over: every joint is continuous.
name: puma560
source: "Seed paper, Table I(c)"
convention: standard
units: {length: mm, angle: deg}
joints:
  - {type: revolute, theta: 0, d: 0,      a: 0,      alpha: -90}
  - {type: revolute, theta: 0, d: 149.09, a: 431.8,  alpha: 0}
  - {type: revolute, theta: 0, d: 0,      a: -20.32, alpha: 90}
  - {type: revolute, theta: 0, d: 433.07, a: 0,      alpha: -90}
  - {type: revolute, theta: 0, d: 0,      a: 0,      alpha: 90}
  - {type: revolute, theta: 0, d: 56.25,  a: 0,      alpha: 0}
