# Printed packaging in a room: a wooden table top, a tiled floor, walls behind, a glossy
# ball. A printed box on a printed box, and one beside them; the prints must not fall
# apart into objects, and the walls are no object.
name: printed_boxes_in_a_room
seed: 4
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0], surface: wood, colour: [180, 140, 95]}
floor: {surface: tiles, colour: [200, 195, 185]}
room: {walls: [-1.5, 2.6, -2.2, 2.2], height: 2.6, surface: paint, colour: [215, 210, 195]}
light: {intensity: 0.8, ambient: 0.35, temperature_k: 5000, direction: [0.2, 0.5, 1.0]}
robot:
  camera: xtion
  mount: {xyz: [0.0, 0.0, 1.05], pitch_deg: 20}
objects:
  - {id: b, type: unknown_box, size: [0.2, 0.14, 0.1], colour: [230, 225, 210], xyz: [1.2, -0.12, 0.72], print: true}
  - {id: a, type: unknown_box, size: [0.12, 0.1, 0.08], colour: [200, 40, 40], on: b, print: true}
  - {id: c, type: unknown_box, size: [0.1, 0.15, 0.18], colour: [40, 90, 170], xyz: [1.25, 0.2, 0.72], print: true}
  - {id: g, type: purple_ball, xyz: [1.05, 0.1, 0.72], gloss: 0.6}
steps:
  - observe: 15
expect:
  - {at: end, holds: ["on(a,b)", "on_table(b)", "on_table(c)", "on_table(g)", "clear(a)", "clear(c)", "clear(g)"], absent: ["clear(b)", "on_table(a)"], agrees: [on, on_table, clear]}
