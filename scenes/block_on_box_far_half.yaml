# A green block on the far half of the striped box. Seen from the robot the box's top is
# at a grazing angle and the sensor reads only a sliver of it along its front edge, so
# the block's foot, level with the box's top, has the box's front face under it in the
# image, as a pin standing behind the box would. The box is taken as deep as it is wide
# from its front, which reaches under the block: the block is on the box.
name: block_on_box_far_half
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
robot:
  camera: xtion
  mount: {xyz: [0.0, 0.0, 1.05], pitch_deg: 20}
  base: {xy: [0.0, 0.0], yaw_deg: 0}
objects:
  - {id: box, type: striped_box, xyz: [1.15, 0.0, 0.72]}
  - {id: g, type: green_block, on: box, offset: [0.075, 0.0]}
steps:
  - observe: 6
expect:
  - after: 1
    holds: ["on(g,box)", "on_table(box)", "clear(g)"]
    absent: ["on_table(g)", "clear(box)"]
