# A blue block far back on the table, its lower half hidden behind a black box. The
# sensor reads the far table top only in patches at this grazing angle, so the table's
# seen extent may end short of the block; the block stands on the plane that the box
# hiding its foot stands on, not on the floor under the table.
name: block_behind_box
seed: 4
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
robot:
  camera: xtion
  mount: {xyz: [0.0, 0.0, 1.05], pitch_deg: 20}
  base: {xy: [0.0, 0.0], yaw_deg: 0}
objects:
  - {id: box, type: black_box, xyz: [1.155, 0.190, 0.72], yaw_deg: 69.0}
  - {id: y1, type: yellow_block, xyz: [1.649, -0.233, 0.72], yaw_deg: -159.9}
  - {id: g, type: green_block, xyz: [1.667, -0.040, 0.72], yaw_deg: -63.6}
  - {id: b, type: blue_block, xyz: [1.619, 0.276, 0.72], yaw_deg: 13.1}
  - {id: y2, type: yellow_block, xyz: [1.251, -0.227, 0.72], yaw_deg: -117.3}
steps:
  - observe: 15
expect:
  - after: 1
    holds: ["on_table(b)", "clear(b)", "on_table(box)", "on_table(g)", "on_table(y1)", "on_table(y2)"]
