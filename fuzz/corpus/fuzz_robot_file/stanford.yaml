# Stanford (Scheinman) arm, RRPRRR, standard D-H (mm, deg), kinematic data of Stanford AIM-177
# (Figure 2.3) as given in Corke's Robotics Toolbox: d1 = 412, d2 = 154, d6 = 263, joint 3 prismatic
# with theta offset -90. AIM-177 gives no joint limits; these are assumed: +-170 deg on the
# revolute joints and d3 in [304.8, 1270] mm (12 to 50 in).
name: stanford
source: "Stanford AIM-177, Fig. 2.3 (via Corke, Robotics Toolbox); limits assumed"
convention: standard
units: {length: mm, angle: deg}
joints:
  - {type: revolute,  theta: 0,   d: 412, a: 0, alpha: -90, limits: [-170, 170]}
  - {type: revolute,  theta: 0,   d: 154, a: 0, alpha: 90,  limits: [-170, 170]}
  - {type: prismatic, theta: -90, d: 0,   a: 0, alpha: 0,   limits: [304.8, 1270]}
  - {type: revolute,  theta: 0,   d: 0,   a: 0, alpha: -90, limits: [-170, 170]}
  - {type: revolute,  theta: 0,   d: 0,   a: 0, alpha: 90,  limits: [-170, 170]}
  - {type: revolute,  theta: 0,   d: 263, a: 0, alpha: 0,   limits: [-170, 170]}
