# Regression: a board across two blocks and a block across two others on a dark table, seen
# from 1.55 m up with the room's wall 1 m beyond the table's far edge (the scene grammar's
# bridges, seed 1, scene 102). Judged over one row, the far wall was as flat as a floor:
# its band at the table's height joined the table's support and tilted the plane by 1-4
# deg, the far half of the table then stood above its plane as a dozen flat objects, and
# blocks were believed on them. It held once flatness was judged over as many rows as a
# face seen square on needs to rise past the sensor's noise.
name: table_tilted_by_a_far_wall
seed: 12861758669432959257
support: table
table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0], surface: laminate, colour: [70, 70, 72]}
floor: {surface: tiles, colour: [150, 150, 150]}
room: {walls: [-2.329187938, 2.79465233, -2.762159533, 1.487721706], height: 2.660579217, surface: paint, colour: [232, 230, 222]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.550216544], pitch_deg: 29.16956977}
  base: {xy: [-0.3711623861, -0.1084083996], yaw_deg: 0}
light: {intensity: 0.9997298343, ambient: 0.4373818025, temperature_k: 5990.630244, direction: [0.3340335927, 0.05362511398, 0.9410344872]}
objects:
  - {id: o1, type: red_block, xyz: [1.114146345, -0.2115920599, 0.72], yaw_deg: 153.7033609, gloss: 0.4511130858}
  - {id: o2, type: blue_block, xyz: [1.017202356, -0.1636864317, 0.72], yaw_deg: 153.7033609}
  - {id: o3, type: unknown_box, size: [0.1237542296, 0.06575021225, 0.01634102567], colour: [149, 205, 64], xyz: [1.065674351, -0.1876392458, 0.78], yaw_deg: 153.7033609, print: true, gloss: 0.4375575159}
  - {id: o4, type: green_block, xyz: [1.340679556, -0.05903512207, 0.72], yaw_deg: 119.6159181, gloss: 0.2683291682}
  - {id: o5, type: red_block, xyz: [1.306734689, 0.0006800151474, 0.72], yaw_deg: 119.6159181}
  - {id: o6, type: green_block, xyz: [1.323707123, -0.02917755346, 0.78], yaw_deg: 119.6159181}
steps:
  - {observe: 15}
expect:
  - {at: end, holds: ["on(o3,o1)", "on(o3,o2)", "on(o6,o4)", "on(o6,o5)", "on_table(o1)", "on_table(o2)", "on_table(o4)", "on_table(o5)", "stable(o3,o1)", "stable(o3,o2)"]}
