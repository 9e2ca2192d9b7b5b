# A robot file with a mistake: joint 2 has no d.
name: bad
units: {length: mm, angle: deg}
joints:
  - {type: revolute, a: 0, alpha: 90, d: 100, theta: 0}
  - {type: revolute, a: 300, alpha: 0, theta: 0}
