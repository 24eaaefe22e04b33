# Fifteen objects of every kind on one table, for timing perception and the KB per frame
# (`scenecheck run tools/bench/scenes/fifteen_objects.yaml --timing`): two towers, a
# bridge across two blocks, a block on a thin plate, a pin, two balls, a cylinder and
# both boxes of the catalog.
name: fifteen_objects
seed: 5
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
robot:
  camera: xtion
  mount: {xyz: [0.0, 0.0, 1.35], pitch_deg: 30}
  base: {xy: [0.0, 0.0], yaw_deg: 0}
objects:
  - {id: t1a, type: red_block, xyz: [0.95, -0.30, 0.72], yaw_deg: 10}
  - {id: t1b, type: green_block, on: t1a}
  - {id: t2a, type: blue_block, xyz: [1.12, -0.30, 0.72], yaw_deg: -15}
  - {id: t2b, type: yellow_block, on: t2a}
  - {id: box, type: black_box, xyz: [1.65, -0.20, 0.72], yaw_deg: 0}
  - {id: stripes, type: striped_box, xyz: [1.35, -0.28, 0.72], yaw_deg: 0}
  - {id: pin, type: blue_pin, xyz: [1.30, 0.12, 0.72], yaw_deg: 0}
  - {id: purple, type: purple_ball, xyz: [1.00, 0.25, 0.72], yaw_deg: 0}
  - {id: pink, type: pink_ball, xyz: [1.60, 0.28, 0.72], yaw_deg: 0}
  - {id: plate, type: unknown_box, size: [0.20, 0.15, 0.02], colour: [200, 200, 190], xyz: [1.30, -0.06, 0.72], yaw_deg: 0}
  - {id: on_plate, type: red_block, on: plate}
  - {id: s1, type: yellow_block, xyz: [1.60, -0.05, 0.72], yaw_deg: 0}
  - {id: s2, type: blue_block, xyz: [1.60, 0.05, 0.72], yaw_deg: 0}
  - {id: top, type: unknown_box, size: [0.06, 0.20, 0.03], colour: [90, 160, 200], xyz: [1.60, 0.0, 0.78], yaw_deg: 0}
  - {id: can, type: unknown_cylinder, size: [0.08, 0.08, 0.15], colour: [60, 120, 60], xyz: [1.05, 0.05, 0.72], yaw_deg: 0}
steps:
  - observe: 60
