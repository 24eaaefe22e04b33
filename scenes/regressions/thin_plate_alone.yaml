# Regression: a thin plate alone on the table (the hunt's missing-on_table-unknown_box_thin,
# seed 7, shrunk to 1 object and 1 step). A piece of its front read apart in a few frames
# became a second object inside the plate's box, which eq. 7 then kept as the bottom of
# on(o1, piece): the plate lost on_table. Beliefs that lie inside another are one solid.
name: thin_plate_alone
seed: 10796941272561614946
support: table
table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.143659353], pitch_deg: 21.4948699}
  base: {xy: [-0.002244402076, -0.004940057208], yaw_deg: 0}
light: {intensity: 0.5238987307, ambient: 0.2292056947, temperature_k: 3892.162375, direction: [0.3, 0.2, 1]}
objects:
  - {id: o1, type: unknown_box, size: [0.1324072328, 0.1705723121, 0.02109052992], colour: [90, 50, 235], xyz: [1.192222302, -0.1410341243, 0.72], yaw_deg: -94.79520007}
steps:
  - {observe: 15}
expect:
  - {at: end, holds: ["on_table(o1)", "clear(o1)"]}
