# A red pin standing behind a black box, its lower half hidden. Its lowest seen points
# are level with the box's top, as a block set on the box's far half would be; but none
# of them lies over the box, whose top is seen, and the box is nearer just below them in
# the image: the pin stands behind the box, on the table, not on it.
name: pin_behind_box
seed: 4
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
robot:
  camera: xtion
  mount: {xyz: [0.0, 0.0, 1.05], pitch_deg: 20}
  base: {xy: [0.0, 0.0], yaw_deg: 0}
objects:
  - {id: blue, type: blue_pin, xyz: [1.495, 0.222, 0.72], yaw_deg: -66.7}
  - {id: far, type: red_pin, xyz: [1.661, -0.248, 0.72], yaw_deg: -9.7}
  - {id: box, type: black_box, xyz: [1.268, -0.209, 0.72], yaw_deg: -22.8}
  - {id: near, type: red_pin, xyz: [1.101, 0.246, 0.72], yaw_deg: 41.2}
  - {id: b, type: blue_block, xyz: [0.910, -0.259, 0.72], yaw_deg: 90.2}
steps:
  - observe: 10
expect:
  - after: 1
    holds: ["on_table(far)", "clear(far)", "on_table(box)", "clear(box)"]
    absent: ["on(far,box)"]
