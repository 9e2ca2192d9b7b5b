# Universal Robots UR5 (CB-series), Universal Robots' published standard D-H parameters (mm, deg):
# d1 = 89.159, a2 = -425, a3 = -392.25, d4 = 109.15, d5 = 94.65, d6 = 82.3, alpha = 90, 0, 0, 90, -90, 0.
# Limits: +-360 deg on every joint, as in UR's specification.
name: ur5
source: "Universal Robots, DH parameters for calculations of kinematics (UR5)"
convention: standard
units: {length: mm, angle: deg}
joints:
  - {type: revolute, theta: 0, d: 89.159, a: 0,       alpha: 90,  limits: [-360, 360]}
  - {type: revolute, theta: 0, d: 0,      a: -425,    alpha: 0,   limits: [-360, 360]}
  - {type: revolute, theta: 0, d: 0,      a: -392.25, alpha: 0,   limits: [-360, 360]}
  - {type: revolute, theta: 0, d: 109.15, a: 0,       alpha: 90,  limits: [-360, 360]}
  - {type: revolute, theta: 0, d: 94.65,  a: 0,       alpha: -90, limits: [-360, 360]}
  - {type: revolute, theta: 0, d: 82.3,   a: 0,       alpha: 0,   limits: [-360, 360]}
