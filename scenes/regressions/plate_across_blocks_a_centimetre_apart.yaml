# Regression, drawn by eval relations --mix broad (seed 1, scene 6): a 9 x 6 x 3 cm plate across
# two yellow blocks. One block's box came out a centimetre taller than the other's, so the
# plate's bottom met only the higher one, on which it would tip; in frames 11 and 12 it was
# believed on one block and unstable. A still scene is at rest: a support its bottom meets
# within on_max_gap_m counts when the higher one cannot hold it. Frames 11-15 each.
name: plate_across_blocks_a_centimetre_apart
seed: 18302980111374137595
support: table
table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0], surface: laminate, colour: [165, 165, 160]}
floor: {surface: parquet, colour: [170, 120, 80]}
room: {walls: [-2.060063469, 3.089255737, -2.876851053, 2.788543928], height: 2.845493587, surface: paint, colour: [215, 210, 195]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.530235182], pitch_deg: 31.53502332}
  base: {xy: [-0.3552388647, -0.1813260205], yaw_deg: 0}
light: {intensity: 0.8922259731, ambient: 0.3903488632, temperature_k: 5323.693817, direction: [-0.1873432179, -0.003950232092, 0.9822865745]}
objects:
  - {id: o1, type: yellow_block, xyz: [1.168662385, -0.2227080744, 0.72], yaw_deg: 128.8286307}
  - {id: o2, type: yellow_block, xyz: [1.102050214, -0.1399439665, 0.72], yaw_deg: 128.8286307}
  - {id: o3, type: unknown_box, size: [0.08624066499, 0.06, 0.03], colour: [82, 25, 150], xyz: [1.135356299, -0.1813260205, 0.78], yaw_deg: 128.8286307}
steps:
  - {observe: 10}
  - {observe: 1}
  - {observe: 1}
  - {observe: 1}
  - {observe: 1}
  - {observe: 1}
expect:
  - {after: 2, holds: ["on(o3,o1)", "on(o3,o2)", "stable(o3,o1)", "stable(o3,o2)"]}
  - {after: 3, holds: ["on(o3,o1)", "on(o3,o2)", "stable(o3,o1)", "stable(o3,o2)"]}
  - {after: 4, holds: ["on(o3,o1)", "on(o3,o2)", "stable(o3,o1)", "stable(o3,o2)"]}
  - {after: 5, holds: ["on(o3,o1)", "on(o3,o2)", "stable(o3,o1)", "stable(o3,o2)"]}
  - {after: 6, holds: ["on(o3,o1)", "on(o3,o2)", "stable(o3,o1)", "stable(o3,o2)"]}
