# A made-up 4-joint arm for the view's tests, in m and rad, with a base and a tool transform, a
# continuous joint and a prismatic one (numbers chosen for the test, not from a real robot).
name: base_tool_test
source: "dhik tests: made-up numbers"
convention: standard
units: {length: m, angle: rad}
base: {xyz: [0.1, -0.2, 0.3], abc: [0.3, 0.2, 0.1]}
tool: {xyz: [0.05, 0, 0.12], abc: [0, 1.2, -0.4]}
joints:
  - {type: revolute,  a: 0.05, alpha: -1.5707963267948966, d: 0.4, theta: 0}
  - {type: revolute,  a: 0.35, alpha: 0, d: 0.0, theta: -1.5707963267948966, limits: [-2, 2]}
  - {type: prismatic, a: 0.0,  alpha: 1.5707963267948966, d: 0.1, theta: 0.2, limits: [0, 0.3]}
  - {type: revolute,  a: 0.0,  alpha: 0, d: 0.08, theta: 0, limits: [-3, 3]}
