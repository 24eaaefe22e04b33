# Regression: a near pin beside a farther box: matched at the box's scale (seed 5, scene 16 of 30).
# Drawn by the scene generator; the KB disagreed with the physical truth at the last frame.
# Checked by tests/tools/eval_test.cpp (every compared fact at the last frame, eq. 9's
# 5 mm boundary band left out).
name: near_pin_beside_far_box
seed: 5767304277796934956
support: table
table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.05], pitch_deg: 20}
  base: {xy: [0, 0], yaw_deg: 0}
light: {intensity: 0.8, ambient: 0.35, temperature_k: 6500, direction: [0.3, 0.2, 1]}
objects:
  - {id: o1, type: blue_block, xyz: [1.638385282, -0.1365402685, 0.72], yaw_deg: 46.5430255}
  - {id: o2, type: green_block, xyz: [1.627106493, -0.2467064796, 0.72], yaw_deg: 50.70656703}
  - {id: o3, type: blue_pin, xyz: [1.038912584, -0.2583730564, 0.72], yaw_deg: 59.44811137}
  - {id: o4, type: purple_ball, xyz: [1.347034669, -0.2526864334, 0.72], yaw_deg: 159.4409383}
  - {id: o5, type: black_box, xyz: [1.278762456, 0.1430280373, 0.72], yaw_deg: 36.06779226}
steps:
  - {observe: 15}
expect:
  - {at: end, holds: ["clear(o1)", "clear(o2)", "clear(o3)", "clear(o4)", "clear(o5)", "on_table(o1)", "on_table(o2)", "on_table(o3)", "on_table(o4)", "on_table(o5)"]}
