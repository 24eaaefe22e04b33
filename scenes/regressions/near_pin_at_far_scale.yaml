# Regression: a near pin matched at the scale of the objects behind it: a floating block (seed 4, scene 27 of 30).
# Drawn by the scene generator; the KB disagreed with the physical truth at the last frame.
# Checked by tests/tools/eval_test.cpp (every compared fact at the last frame, eq. 9's
# 5 mm boundary band left out).
name: near_pin_at_far_scale
seed: 3951657575624309540
support: table
table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.05], pitch_deg: 20}
  base: {xy: [0, 0], yaw_deg: 0}
light: {intensity: 0.8, ambient: 0.35, temperature_k: 6500, direction: [0.3, 0.2, 1]}
objects:
  - {id: o1, type: red_block, xyz: [1.651922471, 0.2765604155, 0.72], yaw_deg: -13.39957996}
  - {id: o2, type: purple_ball, xyz: [0.9942895757, 0.1177803718, 0.72], yaw_deg: -100.3510009}
  - {id: o3, type: red_pin, xyz: [1.112787037, -0.1972129626, 0.72], yaw_deg: -54.38913733}
  - {id: o4, type: yellow_block, xyz: [1.382207314, 0.2736772191, 0.72], yaw_deg: 17.31578644}
  - {id: o5, type: black_box, xyz: [1.471842503, -0.06737255788, 0.72], yaw_deg: 111.7698964}
steps:
  - {observe: 15}
expect:
  - {at: end, holds: ["clear(o1)", "clear(o2)", "clear(o3)", "clear(o4)", "clear(o5)", "on_table(o1)", "on_table(o2)", "on_table(o3)", "on_table(o4)", "on_table(o5)"]}
