# Universal Robots UR10 (CB-series), Universal Robots' published standard D-H parameters (mm, deg):
# d1 = 127.3, a2 = -612, a3 = -572.3, d4 = 163.941, d5 = 115.7, d6 = 92.2, alpha = 90, 0, 0, 90, -90, 0.
# Limits: +-360 deg on every joint, as in UR's specification.
name: ur10
source: "Universal Robots, DH parameters for calculations of kinematics (UR10)"
convention: standard
units: {length: mm, angle: deg}
joints:
  - {type: revolute, theta: 0, d: 127.3,   a: 0,      alpha: 90,  limits: [-360, 360]}
  - {type: revolute, theta: 0, d: 0,       a: -612,   alpha: 0,   limits: [-360, 360]}
  - {type: revolute, theta: 0, d: 0,       a: -572.3, alpha: 0,   limits: [-360, 360]}
  - {type: revolute, theta: 0, d: 163.941, a: 0,      alpha: 90,  limits: [-360, 360]}
  - {type: revolute, theta: 0, d: 115.7,   a: 0,      alpha: -90, limits: [-360, 360]}
  - {type: revolute, theta: 0, d: 92.2,    a: 0,      alpha: 0,   limits: [-360, 360]}
