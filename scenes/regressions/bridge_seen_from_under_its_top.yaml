# Regression, drawn by eval relations --mix broad (seed 1, scene 288): an 11 cm printed plate
# across two printed 5.6 cm boxes. Nothing in the colours or tops cut the plate from the
# boxes whose tops it hides, so all three were one 15 cm object on the table. Under the
# plate's middle the camera sees the table behind its lower edge: an underside, which cuts
# by itself. Frames 11-15 each.
name: bridge_seen_from_under_its_top
seed: 7552699818555321799
support: table
table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0], surface: laminate, colour: [200, 185, 160]}
floor: {surface: tiles, colour: [150, 150, 150]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.066425766], pitch_deg: 22.13610595}
  base: {xy: [-0.1644723523, 0.0905459902], yaw_deg: 0}
light: {intensity: 0.4778039507, ambient: 0.2090392284, temperature_k: 4088.71213, direction: [-0.07268664422, -0.8029169116, 0.5916427003]}
objects:
  - {id: o1, type: unknown_box, size: [0.04075526113, 0.05040542666, 0.05552583699], colour: [18, 197, 179], xyz: [1.242633828, 0.1460720575, 0.72], yaw_deg: -93.72445354, print: true, gloss: 0.110061975}
  - {id: o2, type: unknown_box, size: [0.04075526113, 0.05040542666, 0.05552583699], colour: [76, 56, 0], xyz: [1.235404813, 0.03501992292, 0.72], yaw_deg: -93.72445354, print: true}
  - {id: o3, type: unknown_box, size: [0.1105319136, 0.06, 0.03], colour: [2, 111, 162], xyz: [1.239019321, 0.0905459902, 0.775525837], yaw_deg: -93.72445354, print: true, gloss: 0.2552154155}
steps:
  - {observe: 10}
  - {observe: 1}
  - {observe: 1}
  - {observe: 1}
  - {observe: 1}
  - {observe: 1}
expect:
  - {after: 2, holds: ["on(o3,o1)", "on(o3,o2)", "on_table(o1)", "on_table(o2)", "stable(o3,o1)", "stable(o3,o2)"]}
  - {after: 3, holds: ["on(o3,o1)", "on(o3,o2)", "on_table(o1)", "on_table(o2)", "stable(o3,o1)", "stable(o3,o2)"]}
  - {after: 4, holds: ["on(o3,o1)", "on(o3,o2)", "on_table(o1)", "on_table(o2)", "stable(o3,o1)", "stable(o3,o2)"]}
  - {after: 5, holds: ["on(o3,o1)", "on(o3,o2)", "on_table(o1)", "on_table(o2)", "stable(o3,o1)", "stable(o3,o2)"]}
  - {after: 6, holds: ["on(o3,o1)", "on(o3,o2)", "on_table(o1)", "on_table(o2)", "stable(o3,o1)", "stable(o3,o2)"]}
