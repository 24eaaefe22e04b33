# A red pin near the robot, with a black box and three blocks farther back. Recognition
# matches each object at the scale its own depth gives: the pin's image region meets the
# box's, and the box's the blocks', but the pin is not matched at the scale of the blocks
# behind it (it would be taken for a block on its own body, floating).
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
