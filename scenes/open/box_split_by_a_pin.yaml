# Open: a box beside it is believed in the last frames, near(kb6,o4). The blue pin o1
# stands in front of the black box o4 and splits it in the image; the box's piece to the
# pin's right shows less surface than seg.min_cluster_area_m2 in some frames, and as
# something nearer (the pin) hides the rest of it, it is kept as a hidden strip
# (seg.keep_hidden_strips). Segmentation joins the pieces of a box that a nearer post
# splits, but not in every frame; where the piece is a segment of its own, the KB takes it
# for an object of its own (kb6), beside the box. Drawn by `eval relations --scenes 300 --seed 7`
# (scene 133). The expectations below hold; tests/tools/eval_test.cpp checks them.
name: box_split_by_a_pin
seed: 14074447894894755347
support: table
table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.05], pitch_deg: 20}
  base: {xy: [0, 0], yaw_deg: 0}
light: {intensity: 0.8, ambient: 0.35, temperature_k: 6500, direction: [0.3, 0.2, 1]}
objects:
  - {id: o1, type: blue_pin, xyz: [1.107246721, -0.0785182121, 0.72], yaw_deg: -53.97604967}
  - {id: o2, type: blue_block, xyz: [0.9487932955, -0.06479346964, 0.72], yaw_deg: 151.3406717}
  - {id: o3, type: red_block, xyz: [1.06705733, -0.2775760009, 0.72], yaw_deg: 134.3896971}
  - {id: o4, type: black_box, xyz: [1.472887917, -0.05307320396, 0.72], yaw_deg: 144.9856111}
  - {id: o5, type: blue_pin, xyz: [1.032744763, 0.2280618197, 0.72], yaw_deg: 146.9852612}
steps:
  - {observe: 15}
expect:
  - {at: end, holds: ["on_table(o4)", "clear(o4)", "on_table(o1)", "near(o1,o2)"]}
