# Regression, drawn by eval relations --mix broad (seed 1, scene 130): a brown cylinder
# 9.7 cm across and 20 cm tall, twice the catalog's black box in height and dark enough
# for its colour, was split as two stacked copies of that 20 x 15 x 10 cm box, and its
# upper half believed an object on the lower. A stacked copy is as long as its model.
# Frames 11-15 each.
name: cylinder_twice_a_catalog_box_tall
seed: 11157350391144628799
support: table
table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0], surface: wood, colour: [205, 165, 120]}
floor: {surface: tiles, colour: [200, 195, 185]}
room: {walls: [-1.09766651, 3.525278812, -1.950064543, 2.805300878], height: 2.833103166, surface: paint, colour: [232, 230, 222]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.236940823], pitch_deg: 15.50306092}
  base: {xy: [0.2459750475, 0.07148917484], yaw_deg: 0}
light: {intensity: 0.3691295037, ambient: 0.1614941579, temperature_k: 5867.118845, direction: [0.2761848438, 0.2807102282, 0.9191973128]}
objects:
  - {id: o1, type: unknown_cylinder, size: [0.09696649105, 0.09696649105, 0.2004354324], colour: [141, 103, 91], xyz: [1.334968289, -0.01471343718, 0.72], yaw_deg: -123.3320061}
  - {id: o2, type: blue_block, xyz: [1.05087138, 0.1903738526, 0.72], yaw_deg: -74.79037764}
  - {id: o3, type: blue_block, xyz: [1.06864221, 0.1250097211, 0.72], yaw_deg: -74.79037764}
  - {id: o4, type: green_block, xyz: [1.059756795, 0.1576917869, 0.78], yaw_deg: -74.79037764, gloss: 0.1786076569}
steps:
  - {observe: 10}
  - {observe: 1}
  - {observe: 1}
  - {observe: 1}
  - {observe: 1}
  - {observe: 1}
expect:
  - {after: 2, holds: ["clear(o1)", "on_table(o1)", "on(o4,o2)", "on(o4,o3)"]}
  - {after: 3, holds: ["clear(o1)", "on_table(o1)", "on(o4,o2)", "on(o4,o3)"]}
  - {after: 4, holds: ["clear(o1)", "on_table(o1)", "on(o4,o2)", "on(o4,o3)"]}
  - {after: 5, holds: ["clear(o1)", "on_table(o1)", "on(o4,o2)", "on(o4,o3)"]}
  - {after: 6, holds: ["clear(o1)", "on_table(o1)", "on(o4,o2)", "on(o4,o3)"]}
