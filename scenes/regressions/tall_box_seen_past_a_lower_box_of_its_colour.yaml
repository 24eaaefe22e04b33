# Regression: a 19 cm box standing just behind a 13 cm one of its colour, turned 20 deg
# to it. A back corner of the nearer box touches the tall box's face, and the wedge
# between them shows that face down below the nearer top's height. The cut at the nearer
# top gave the nearer box every point below its top, that face included: the nearer
# box's outline then took in the tall box's foot, and the tall box was believed on it. It
# held once the points the camera sees behind the lower top that go on down a wall of the
# part above went with that part: a box's walls stand under its top, and its far ones
# face away. (A real recording showed the same: learn24 of the mOSD learn set.) Of two
# colours it is still open: scenes/open/tall_box_seen_past_a_lower_box.yaml.
name: tall_box_seen_past_a_lower_box_of_its_colour
seed: 3
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.0, 0.0, 0.0]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.30], pitch_deg: 40}
  base: {xy: [0, 0], yaw_deg: 0}
objects:
  - {id: low, type: unknown_box, size: [0.08, 0.20, 0.13], colour: [200, 40, 40], xyz: [0.78, 0.0, 0.72], yaw_deg: 20}
  - {id: tall, type: unknown_box, size: [0.07, 0.10, 0.19], colour: [200, 40, 40], xyz: [0.881, -0.01, 0.72]}
steps:
  - observe: 15
expect:
  - {at: end, holds: ["on_table(low)", "on_table(tall)", "clear(low)", "clear(tall)"]}
