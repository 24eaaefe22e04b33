# A red pin near the robot, with a black box and three blocks farther back. The pin's
# image region meets the box's, and the box's the blocks': they are matched together, at
# a scale that fits the farther objects. There only a block template fits on the pin's
# body; the pin's segment is then matched again at its own scale, where the pin is found
# (taken for that block, it would float above the table).
name: pin_before_blocks
seed: 3
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
robot:
  camera: xtion
  mount: {xyz: [0.0, 0.0, 1.05], pitch_deg: 20}
  base: {xy: [0.0, 0.0], yaw_deg: 0}
objects:
  - {id: r, type: red_block, xyz: [1.652, 0.277, 0.72], yaw_deg: -13.4}
  - {id: ball, type: purple_ball, xyz: [0.994, 0.118, 0.72], yaw_deg: -100.4}
  - {id: pin, type: red_pin, xyz: [1.113, -0.197, 0.72], yaw_deg: -54.4}
  - {id: y, type: yellow_block, xyz: [1.382, 0.274, 0.72], yaw_deg: 17.3}
  - {id: box, type: black_box, xyz: [1.472, -0.067, 0.72], yaw_deg: 111.8}
steps:
  - observe: 10
expect:
  - after: 1
    holds: ["on_table(pin)", "clear(pin)", "on_table(box)", "on_table(r)", "on_table(y)", "on_table(ball)"]
