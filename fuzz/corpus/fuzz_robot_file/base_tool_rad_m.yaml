name: withtool
convention: modified
units: {length: m, angle: rad}
base: {xyz: [0.1, 0, 0.2], abc: [0, 0, 3.14159]}
tool: {xyz: [0, 0, 0.1]}
joints:
  - {name: j1, type: revolute, a: 0, alpha: 0, d: 0.3, theta: 0, continuous: true}
  - {name: j2, type: prismatic, a: 0.1, alpha: -1.5708, d: 0, theta: 0, limits: [-0.5, 0.5]}
  - {type: revolute, a: 0.2, alpha: 0, d: 0, theta: 0.5, limits: [-3, 3]}
