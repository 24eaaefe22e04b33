# Regression: a pin behind a box, its foot level with the box's top: taken to rest on it (seed 2, scene 20 of 30).
# Drawn by the scene generator; the KB disagreed with the physical truth at the last frame.
# Checked by tests/tools/eval_test.cpp (every compared fact at the last frame, eq. 9's
# 5 mm boundary band left out).
name: pin_behind_box_level_with_top
seed: 13899241451518534232
support: table
table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.05], pitch_deg: 20}
  base: {xy: [0, 0], yaw_deg: 0}
light: {intensity: 0.8, ambient: 0.35, temperature_k: 6500, direction: [0.3, 0.2, 1]}
objects:
  - {id: o1, type: blue_pin, xyz: [1.495036904, 0.2216392857, 0.72], yaw_deg: -66.67811176}
  - {id: o2, type: red_pin, xyz: [1.661516334, -0.2475360106, 0.72], yaw_deg: -9.712091456}
  - {id: o3, type: black_box, xyz: [1.268418457, -0.2093187234, 0.72], yaw_deg: -22.75699081}
  - {id: o4, type: red_pin, xyz: [1.100753605, 0.2458118454, 0.72], yaw_deg: 41.24228328}
  - {id: o5, type: blue_block, xyz: [0.9101147137, -0.258533406, 0.72], yaw_deg: 90.21950806}
steps:
  - {observe: 15}
expect:
  - {at: end, holds: ["clear(o1)", "clear(o2)", "clear(o3)", "clear(o4)", "clear(o5)", "on_table(o1)", "on_table(o2)", "on_table(o3)", "on_table(o4)", "on_table(o5)"]}
