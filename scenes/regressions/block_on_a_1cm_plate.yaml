# Regression, drawn by eval relations --mix broad (seed 1, scene 26): a green block on a green
# plate 1.3 cm thick, seen from 0.9 m up. The cut between a block and the plate it stands
# on needed 2 cm of plate below the cut, so the plate was taken as the block's foot and
# the block believed on the table. Frames 11-15 each.
name: block_on_a_1cm_plate
seed: 8826514072452250853
support: table
table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0], surface: wood, colour: [120, 85, 60]}
floor: {surface: tiles, colour: [150, 150, 150]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 0.9179062098], pitch_deg: 11.7454218}
  base: {xy: [-0.3061181829, 0.09975362113], yaw_deg: 0}
light: {intensity: 0.3672252206, ambient: 0.160661034, temperature_k: 5965.289708, direction: [0.008763088385, 0.2962119553, 0.9550820309]}
objects:
  - {id: o1, type: unknown_box, size: [0.1282865953, 0.1480136786, 0.01334753578], colour: [107, 183, 38], xyz: [1.106800418, 0.09975362113, 0.72], yaw_deg: 110.8741728, gloss: 0.3516340499}
  - {id: o2, type: green_block, on: o1, offset: [-0.01953985616, 0.02140163936], gloss: 0.2993445307}
steps:
  - {observe: 10}
  - {observe: 1}
  - {observe: 1}
  - {observe: 1}
  - {observe: 1}
  - {observe: 1}
expect:
  - {after: 2, holds: ["on(o2,o1)", "on_table(o1)", "stable(o2,o1)"]}
  - {after: 3, holds: ["on(o2,o1)", "on_table(o1)", "stable(o2,o1)"]}
  - {after: 4, holds: ["on(o2,o1)", "on_table(o1)", "stable(o2,o1)"]}
  - {after: 5, holds: ["on(o2,o1)", "on_table(o1)", "stable(o2,o1)"]}
  - {after: 6, holds: ["on(o2,o1)", "on_table(o1)", "stable(o2,o1)"]}
