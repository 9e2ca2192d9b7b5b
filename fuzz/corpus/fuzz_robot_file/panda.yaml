# Franka Emika Panda, modified (Craig) D-H from Franka's robot and interface specification (mm, deg);
# the flange (d = 107 mm after joint 7) is the tool transform. Limits are Franka's, converted from
# rad (2.8973, 1.7628, [-3.0718, -0.0698], [-0.0175, 3.7525]) to deg.
name: panda
source: "Franka Emika, Robot and interface specifications (Panda)"
convention: modified
units: {length: mm, angle: deg}
tool: {xyz: [0, 0, 107], abc: [0, 0, 0]}
joints:
  - {type: revolute, a: 0,     alpha: 0,   d: 333, theta: 0, limits: [-166.0031, 166.0031]}
  - {type: revolute, a: 0,     alpha: -90, d: 0,   theta: 0, limits: [-101.0010, 101.0010]}
  - {type: revolute, a: 0,     alpha: 90,  d: 316, theta: 0, limits: [-166.0031, 166.0031]}
  - {type: revolute, a: 82.5,  alpha: 90,  d: 0,   theta: 0, limits: [-176.0012, -3.9992]}
  - {type: revolute, a: -82.5, alpha: -90, d: 384, theta: 0, limits: [-166.0031, 166.0031]}
  - {type: revolute, a: 0,     alpha: 90,  d: 0,   theta: 0, limits: [-1.0027, 215.0024]}
  - {type: revolute, a: 88,    alpha: 90,  d: 0,   theta: 0, limits: [-166.0031, 166.0031]}
