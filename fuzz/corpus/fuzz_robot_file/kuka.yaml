# The "Kuka robot" of the seed paper's Table I(b), exactly as printed (standard D-H, mm, deg).
# The paper names no model and prints no joint limits: every joint is continuous here.
name: kuka
source: "Seed paper, Table I(b)"
convention: standard
units: {length: mm, angle: deg}
joints:
  - {type: revolute, theta: 0, d: 700,  a: 750,  alpha: -90}
  - {type: revolute, theta: 0, d: 0,    a: 1250, alpha: 0}
  - {type: revolute, theta: 0, d: 0,    a: -55,  alpha: -90}
  - {type: revolute, theta: 0, d: 1500, a: 0,    alpha: 90}
  - {type: revolute, theta: 0, d: 0,    a: 0,    alpha: 90}
  - {type: revolute, theta: 0, d: -230, a: 0,    alpha: 180}
