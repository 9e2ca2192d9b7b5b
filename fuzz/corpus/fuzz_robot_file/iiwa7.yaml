# KUKA LBR iiwa 7 R800, 7-DoF, standard D-H (mm, deg): d = 340, 0, 400, 0, 400, 0, 126 (flange),
# a = 0, alpha alternating -90/90. Limits from KUKA's LBR iiwa specification: +-170, +-120, +-170,
# +-120, +-170, +-120, +-175 deg. It stands in for the seed paper's 7-DoF robot (Table IV), whose
# D-H table (Ivlev and Graser, 1998) is not published in the paper.
name: iiwa7
source: "KUKA LBR iiwa 7 R800 specification; stand-in for the seed paper's Table IV robot"
convention: standard
units: {length: mm, angle: deg}
joints:
  - {type: revolute, theta: 0, d: 340, a: 0, alpha: -90, limits: [-170, 170]}
  - {type: revolute, theta: 0, d: 0,   a: 0, alpha: 90,  limits: [-120, 120]}
  - {type: revolute, theta: 0, d: 400, a: 0, alpha: -90, limits: [-170, 170]}
  - {type: revolute, theta: 0, d: 0,   a: 0, alpha: 90,  limits: [-120, 120]}
  - {type: revolute, theta: 0, d: 400, a: 0, alpha: -90, limits: [-170, 170]}
  - {type: revolute, theta: 0, d: 0,   a: 0, alpha: 90,  limits: [-120, 120]}
  - {type: revolute, theta: 0, d: 126, a: 0, alpha: 0,   limits: [-175, 175]}
