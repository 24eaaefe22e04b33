# A black box seen along its long side, whose outline the striped box's template fits
# and whose dark, unsaturated colours the H-S histogram does not tell from the striped
# box's cream. The striped box is 5 cm taller than anything the depth shows there, so the
# match is rejected; taken for the larger box, the black box would be near the blocks and
# the ball around it.
name: black_box_and_striped_template
seed: 4
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
robot:
  camera: xtion
  mount: {xyz: [0.0, 0.0, 1.05], pitch_deg: 20}
  base: {xy: [0.0, 0.0], yaw_deg: 0}
objects:
  - {id: r, type: red_block, xyz: [1.462, -0.018, 0.72], yaw_deg: 128.1}
  - {id: b, type: blue_block, xyz: [1.469, 0.091, 0.72], yaw_deg: 161.6}
  - {id: pin, type: red_pin, xyz: [1.578, -0.242, 0.72], yaw_deg: -69.2}
  - {id: box, type: black_box, xyz: [1.093, -0.125, 0.72], yaw_deg: -132.4}
  - {id: ball, type: purple_ball, xyz: [1.092, 0.252, 0.72], yaw_deg: 178.6}
steps:
  - observe: 10
expect:
  - after: 1
    holds: ["on_table(box)", "clear(box)", "near(b,r)"]
    absent: ["near(b,box)", "near(ball,box)", "near(box,r)", "near(box,pin)"]
