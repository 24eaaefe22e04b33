# Open: a 19 cm box standing just behind a 13 cm one of another colour, turned 20 deg to
# it. A back corner of the nearer box touches the tall box's face, and the wedge between
# them shows that face down below the nearer top's height. The face's rows level with
# the nearer top read up-facing (their normals mix with that top near the corner), so
# the tall box's piece is cut there, the face below comes apart as a part of its own,
# and that part hides the tall box's foot: the tall box is believed on the nearer one,
# and neither on_table(tall) nor clear(low) is. Giving those rows to the wall they go on
# down fixed it here, but took from a block on a 1.3 cm plate of its colour the only top
# seen of the plate (scenes/regressions/block_on_a_1cm_plate.yaml): the rows testify to a
# surface the face meets, whichever part they belong to. Of one colour, the two boxes
# are right (tall_box_seen_past_a_lower_box_of_its_colour in scenes/regressions/). The
# expectations below hold; tests/tools/eval_test.cpp checks them.
name: tall_box_seen_past_a_lower_box
seed: 3
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.0, 0.0, 0.0]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.30], pitch_deg: 40}
  base: {xy: [0, 0], yaw_deg: 0}
objects:
  - {id: low, type: unknown_box, size: [0.08, 0.20, 0.13], colour: [200, 40, 40], xyz: [0.78, 0.0, 0.72], yaw_deg: 20}
  - {id: tall, type: unknown_box, size: [0.07, 0.10, 0.19], colour: [60, 70, 200], xyz: [0.881, -0.01, 0.72]}
steps:
  - observe: 15
expect:
  - {at: end, holds: ["on_table(low)", "clear(tall)"]}
