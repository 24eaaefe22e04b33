# Regression, drawn by eval relations --mix broad (seed 1, scene 276): a black box on two
# yellow blocks that it hides but for a strip of their fronts (a quarter of each in view).
# Each strip was too little surface to be an object, so the box floated and was dropped:
# nothing at all was believed. A fragment that holds a seen object up is kept as its
# support. Frames 11-15 each.
name: box_on_two_blocks_it_hides
seed: 10547275397835854782
support: table
table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0], surface: wood, colour: [205, 165, 120]}
floor: {surface: tiles, colour: [200, 195, 185]}
room: {walls: [-1.771645197, 4.065147216, -1.726855117, 1.985467073], height: 2.800563988, surface: paint, colour: [215, 210, 195]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.562427912], pitch_deg: 27.78863903}
  base: {xy: [0.1099081031, 0.1943492498], yaw_deg: 0}
light: {intensity: 0.5105178201, ambient: 0.2233515463, temperature_k: 3835.686107, direction: [-0.214994315, -0.4894425758, 0.8451173939]}
objects:
  - {id: o1, type: yellow_block, xyz: [1.243617581, 0.2380240001, 0.72], yaw_deg: -77.01703681}
  - {id: o2, type: yellow_block, xyz: [1.263756447, 0.1506744994, 0.72], yaw_deg: -77.01703681}
  - {id: o3, type: black_box, xyz: [1.253687014, 0.1943492498, 0.78], yaw_deg: -77.01703681}
steps:
  - {observe: 10}
  - {observe: 1}
  - {observe: 1}
  - {observe: 1}
  - {observe: 1}
  - {observe: 1}
expect:
  - {after: 2, holds: ["on(o3,o1)", "on(o3,o2)", "on_table(o1)", "on_table(o2)", "clear(o3)"]}
  - {after: 3, holds: ["on(o3,o1)", "on(o3,o2)", "on_table(o1)", "on_table(o2)", "clear(o3)"]}
  - {after: 4, holds: ["on(o3,o1)", "on(o3,o2)", "on_table(o1)", "on_table(o2)", "clear(o3)"]}
  - {after: 5, holds: ["on(o3,o1)", "on(o3,o2)", "on_table(o1)", "on_table(o2)", "clear(o3)"]}
  - {after: 6, holds: ["on(o3,o1)", "on(o3,o2)", "on_table(o1)", "on_table(o2)", "clear(o3)"]}
