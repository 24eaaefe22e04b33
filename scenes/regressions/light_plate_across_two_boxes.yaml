# Regression: a pale plate across two boxes (the scene grammar's bridges, seed 1, scene 0),
# seen from 1.34 m up. The plate's lit top and its shaded front read as two greys, and
# where they meet runs across the top, as where a far block's top meets a near one's: the
# front was split off as an object of its own and the plate believed on the table. The
# front shows no top of its own where the camera would read one: it is the plate's side.
name: light_plate_across_two_boxes
seed: 9021294660820647873
support: table
table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.340658959], pitch_deg: 25.6654516}
  base: {xy: [-0.1473629768, 0.05355668372], yaw_deg: 0}
light: {intensity: 0.8278658144, ambient: 0.3621912938, temperature_k: 5874.524323, direction: [0.3, 0.2, 1]}
objects:
  - {id: o1, type: unknown_box, size: [0.05450660289, 0.0563467887, 0.04850372072], colour: [55, 36, 156], xyz: [1.377519849, 0.06933217994, 0.72], yaw_deg: -158.5335158}
  - {id: o2, type: unknown_box, size: [0.05450660289, 0.0563467887, 0.04850372072], colour: [236, 79, 100], xyz: [1.297285383, 0.0377811875, 0.72], yaw_deg: -158.5335158}
  - {id: o3, type: unknown_box, size: [0.07170844552, 0.06, 0.03], colour: [228, 209, 237], xyz: [1.337402616, 0.05355668372, 0.7685037207], yaw_deg: -158.5335158}
steps:
  - {observe: 15}
expect:
  - {at: end, holds: ["on(o3,o1)", "on(o3,o2)", "stable(o3,o1)", "stable(o3,o2)", "clear(o3)"]}
