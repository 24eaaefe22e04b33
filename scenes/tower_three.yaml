# A three-block tower (the goal state of the paper's Fig. 1): a on b on c, c on the table.
name: tower_three
seed: 2
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
robot:
  camera: xtion
  mount: {xyz: [0.0, 0.0, 1.05], pitch_deg: 20}
  base: {xy: [0.0, 0.0], yaw_deg: 0}
objects:
  - {id: c, type: blue_block, xyz: [1.20, 0.02, 0.72], yaw_deg: 10}
  - {id: b, type: green_block, on: c}
  - {id: a, type: red_block, on: b}
steps:
  - observe: 10
expect:
  - after: 1
    holds: ["on(a,b)", "on(b,c)", "on_table(c)", "clear(a)", "handempty"]
    absent: ["clear(b)", "clear(c)", "on_table(a)", "on_table(b)"]
