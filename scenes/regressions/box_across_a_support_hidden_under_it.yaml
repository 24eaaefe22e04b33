# Regression, drawn by eval relations --mix broad (seed 1, scene 42): a 20 x 15 x 10 cm black
# box across two 9 cm boxes; the far support shows only its lower half (4 cm of it), so the
# box was believed on the near one alone, unstable, in every frame. A still scene is at
# rest: the KB raises the hidden top to the box it must be holding, where the camera does
# not see through that space. Frames 11-15 each.
name: box_across_a_support_hidden_under_it
seed: 16197742596948616718
support: table
table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0], surface: laminate, colour: [225, 225, 220]}
floor: {surface: parquet, colour: [195, 155, 105]}
room: {walls: [-1.579833797, 3.541015533, -2.806195659, 2.762339526], height: 2.751416527, surface: paint, colour: [215, 210, 195]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.434898091], pitch_deg: 18.62666052}
  base: {xy: [-0.3682270789, 0.00505448424], yaw_deg: 0}
light: {intensity: 0.8978288359, ambient: 0.3928001157, temperature_k: 6000.785871, direction: [-0.2283190303, -0.2033892159, 0.9521046409]}
objects:
  - {id: o1, type: unknown_box, size: [0.05072994643, 0.05408360681, 0.08997166425], colour: [66, 231, 28], xyz: [1.113298175, 0.2167616746, 0.72], yaw_deg: -22.54290846, print: true, gloss: 0.152095658}
  - {id: o2, type: unknown_box, size: [0.05072994643, 0.05408360681, 0.08997166425], colour: [76, 153, 171], xyz: [1.218701367, 0.1730097354, 0.72], yaw_deg: -22.54290846}
  - {id: o3, type: black_box, xyz: [1.165999771, 0.194885705, 0.8099716643], yaw_deg: -22.54290846}
  - {id: o4, type: yellow_block, xyz: [1.321608294, -0.1726625744, 0.72], yaw_deg: -160.5913834, gloss: 0.5254837208}
  - {id: o5, type: red_block, xyz: [1.252841249, -0.1968908987, 0.72], yaw_deg: -160.5913834}
  - {id: o6, type: red_block, xyz: [1.287224772, -0.1847767365, 0.78], yaw_deg: -160.5913834, gloss: 0.5486290761}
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
