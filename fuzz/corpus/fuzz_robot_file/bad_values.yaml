units: {length: mm, angle: deg}
joints:
  - {type: revolute, a: .nan, alpha: 1e400, d: +5, theta: 0x10, limits: [10, -10]}
  - {type: prismatic, a: 0, alpha: 0, d: 0, theta: 0, continuous: true}
