# SCARA, exactly as printed in the seed paper's Table I(d) (standard D-H, mm, deg); joint 3 is
# prismatic (d3 is the variable). The paper prints no limits; the revolute joints are continuous and
# d3 gets [0, 300] mm, an assumption that covers every solution the paper prints (20 to 86 mm).
# With alpha2 = 180 the tool's z-axis always points down: only orientations (A, 0, 180) are reachable.
name: scara
source: "Seed paper, Table I(d); d3 limits assumed"
convention: standard
units: {length: mm, angle: deg}
joints:
  - {type: revolute,  theta: 0, d: 0,     a: 250, alpha: 0}
  - {type: revolute,  theta: 0, d: 0,     a: 350, alpha: 180}
  - {type: prismatic, theta: 0, d: 0,     a: 0,   alpha: 0, limits: [0, 300]}
  - {type: revolute,  theta: 0, d: 114.5, a: 0,   alpha: 0}
