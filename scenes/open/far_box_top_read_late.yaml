# Regression: a far box read without its top in its first frames: the guess outweighed what was seen (seed 1, scene 261 of 300).
# Drawn by the scene generator; the KB disagreed with the physical truth at the last frame.
# Open: near(o4,o5) is believed at the last frame. The far box o4 (unknown to the KB:
# its type is not recognised) is placed 3 cm short of its true centre, towards the
# camera, and its yaw 0.17 rad off; together they shrink the gap eq. 9 measures by 1 cm
# where the truth has 3 cm to spare. The expectations below hold; tests/tools/eval_test.cpp
# checks them.
name: far_box_top_read_late
seed: 11807189991977949568
support: table
table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.05], pitch_deg: 20}
  base: {xy: [0, 0], yaw_deg: 0}
light: {intensity: 0.8, ambient: 0.35, temperature_k: 6500, direction: [0.3, 0.2, 1]}
objects:
  - {id: o1, type: pink_ball, xyz: [0.9762345553, -0.2438371052, 0.72], yaw_deg: -42.02106552}
  - {id: o2, type: blue_pin, xyz: [1.58145565, -0.2560762189, 0.72], yaw_deg: 53.28230119}
  - {id: o3, type: blue_block, xyz: [1.277685778, -0.2158454519, 0.72], yaw_deg: -162.7971943}
  - {id: o4, type: black_box, xyz: [1.488289289, 0.1217474012, 0.72], yaw_deg: -160.1178649}
  - {id: o5, type: black_box, xyz: [1.000724242, 0.1226354597, 0.72], yaw_deg: 7.477638789}
steps:
  - {observe: 15}
expect:
  - {at: end, holds: ["clear(o1)", "clear(o2)", "clear(o3)", "clear(o4)", "clear(o5)", "on_table(o1)", "on_table(o2)", "on_table(o3)", "on_table(o4)", "on_table(o5)"]}
