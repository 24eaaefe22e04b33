# Regression: a pin just behind a box's corner: read as blocks on its body (seed 4, scene 16 of 30).
# Drawn by the scene generator; the KB disagreed with the physical truth at the last frame.
# Checked by tests/tools/eval_test.cpp (every compared fact at the last frame, eq. 9's
# 5 mm boundary band left out).
name: pin_behind_box_corner
seed: 839435313147236996
support: table
table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.05], pitch_deg: 20}
  base: {xy: [0, 0], yaw_deg: 0}
light: {intensity: 0.8, ambient: 0.35, temperature_k: 6500, direction: [0.3, 0.2, 1]}
objects:
  - {id: o1, type: blue_pin, xyz: [1.290867375, 0.06960593974, 0.72], yaw_deg: -5.523869629}
  - {id: o2, type: black_box, xyz: [1.102016534, 0.07520087004, 0.72], yaw_deg: -134.1517054}
  - {id: o3, type: blue_pin, xyz: [1.594294453, -0.2412038979, 0.72], yaw_deg: -72.09440538}
  - {id: o4, type: green_block, xyz: [1.051162082, -0.2788379176, 0.72], yaw_deg: 120.977249}
  - {id: o5, type: red_pin, xyz: [1.635763935, 0.03594772104, 0.72], yaw_deg: -43.1974609}
steps:
  - {observe: 15}
expect:
  - {at: end, holds: ["clear(o1)", "clear(o2)", "clear(o3)", "clear(o4)", "clear(o5)", "on_table(o1)", "on_table(o2)", "on_table(o3)", "on_table(o4)", "on_table(o5)"]}
