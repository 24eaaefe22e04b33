# Regression: a 1.9 cm plate running away from a camera 1.8 m up, with a box across its
# middle that hides all of its width. The camera sees a near piece of the plate and a far
# one, one above the other in the image, at the yaws of their cuts; the occluded-part join
# (side by side, one yaw) never joined them, the box stood on neither piece and was not
# believed on the plate. It held once two thin pieces of one colour at one height were one
# plate where the camera reads, between them, the plate's top or what stands on it.
name: box_across_a_plate_cutting_it_in_two
seed: 3
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
robot:
  camera: xtion
  mount: {xyz: [0.0, 0.0, 1.8], pitch_deg: 45}
  base: {xy: [0.0, 0.0], yaw_deg: 0}
objects:
  - {id: plate, type: unknown_box, size: [0.32, 0.05, 0.019], colour: [230, 200, 40], xyz: [1.0, 0.0, 0.72], yaw_deg: 0}
  - {id: b, type: unknown_box, size: [0.06, 0.08, 0.04], colour: [40, 60, 200], on: plate}
steps:
  - observe: 15
expect:
  - {at: end, holds: ["on(b,plate)", "on_table(plate)", "clear(b)"]}
