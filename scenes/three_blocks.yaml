# The paper's three-block start state (Fig. 1, S0): every block on the table and clear.
name: three_blocks
seed: 1
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}   # top at z = 0.72
robot:
  camera: xtion
  mount: {xyz: [0.0, 0.0, 1.05], pitch_deg: 20}
  base: {xy: [0.0, 0.0], yaw_deg: 0}
objects:
  - {id: a, type: red_block, xyz: [1.15, -0.16, 0.72]}
  - {id: b, type: green_block, xyz: [1.20, 0.0, 0.72], yaw_deg: 15}
  - {id: c, type: blue_block, xyz: [1.15, 0.16, 0.72]}
steps:
  - observe: 10
expect:
  - after: 1
    holds: ["on_table(a)", "on_table(b)", "on_table(c)", "clear(a)", "clear(b)", "clear(c)", "handempty"]
    absent: ["on(a,b)", "on(b,c)", "on(a,c)", "on(c,b)"]
