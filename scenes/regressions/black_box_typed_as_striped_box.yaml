# Regression: a black box typed as the taller striped box: near its neighbours (relations eval seed 4, scene 17 of 30).
# Drawn by the scene generator; the KB disagreed with the physical truth at the last frame.
# Checked by tests/tools/eval_test.cpp (every compared fact at the last frame, eq. 9's
# 5 mm boundary band left out).
name: black_box_typed_as_striped_box
seed: 2218886366994306473
support: table
table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.05], pitch_deg: 20}
  base: {xy: [0, 0], yaw_deg: 0}
light: {intensity: 0.8, ambient: 0.35, temperature_k: 6500, direction: [0.3, 0.2, 1]}
objects:
  - {id: o1, type: red_block, xyz: [1.46211727, -0.01841173113, 0.72], yaw_deg: 128.0537393}
  - {id: o2, type: blue_block, xyz: [1.468525631, 0.09076779178, 0.72], yaw_deg: 161.5683391}
  - {id: o3, type: red_pin, xyz: [1.578063198, -0.2419368022, 0.72], yaw_deg: -69.16433125}
  - {id: o4, type: black_box, xyz: [1.093058697, -0.1245246019, 0.72], yaw_deg: -132.3555678}
  - {id: o5, type: purple_ball, xyz: [1.091732885, 0.2516299926, 0.72], yaw_deg: 178.6244093}
steps:
  - {observe: 15}
expect:
  - {at: end, holds: ["clear(o1)", "clear(o2)", "clear(o3)", "clear(o4)", "clear(o5)", "on_table(o1)", "on_table(o2)", "on_table(o3)", "on_table(o4)", "on_table(o5)"]}
