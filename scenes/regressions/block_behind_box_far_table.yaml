# Regression: a block behind a box, the far table read in patches: its foot on the floor (seed 4, scene 21 of 30).
# Drawn by the scene generator; the KB disagreed with the physical truth at the last frame.
# Checked by tests/tools/eval_test.cpp (every compared fact at the last frame, eq. 9's
# 5 mm boundary band left out).
name: block_behind_box_far_table
seed: 2539660632347424979
support: table
table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.05], pitch_deg: 20}
  base: {xy: [0, 0], yaw_deg: 0}
light: {intensity: 0.8, ambient: 0.35, temperature_k: 6500, direction: [0.3, 0.2, 1]}
objects:
  - {id: o1, type: black_box, xyz: [1.155106544, 0.1899784369, 0.72], yaw_deg: 68.98001171}
  - {id: o2, type: yellow_block, xyz: [1.649171313, -0.2328744354, 0.72], yaw_deg: -159.8622174}
  - {id: o3, type: green_block, xyz: [1.667258296, -0.03995850368, 0.72], yaw_deg: -63.60586966}
  - {id: o4, type: blue_block, xyz: [1.619253686, 0.2762235899, 0.72], yaw_deg: 13.07066758}
  - {id: o5, type: yellow_block, xyz: [1.251118364, -0.2273224461, 0.72], yaw_deg: -117.3230103}
steps:
  - {observe: 15}
expect:
  - {at: end, holds: ["clear(o1)", "clear(o2)", "clear(o3)", "clear(o4)", "clear(o5)", "on_table(o1)", "on_table(o2)", "on_table(o3)", "on_table(o4)", "on_table(o5)"]}
