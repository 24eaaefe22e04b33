# Regression: a pyramid of a green and a blue block under a blue one, lit by a 3433 K bulb
# (broad mix seed 1, scene 175 of 300). The camera saw the blocks' blue channel at half of
# daylight's: LINE-MOD matched both typed blocks by shape, their H-S histograms correlated
# -0.02 and 0.28 with the models' (0.4 needed), and the KB held the pyramid as one untyped
# lump: 10 facts wrong. Frames are now white balanced before their colours are read.
# Checked by tests/tools/eval_test.cpp (every compared fact at the last frame, eq. 9's
# 5 mm boundary band left out).
name: pyramid_under_a_warm_light
seed: 14519675210369228953
support: table
table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0]}
room: {walls: [-1.270558826, 3.569251581, -1.842157977, 2.5642761], height: 2.693980884, surface: paint, colour: [200, 210, 215]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 0.8636747948], pitch_deg: 13.18214774}
  base: {xy: [-0.07419244983, 0.1256973671], yaw_deg: 0}
light: {intensity: 0.7349480227, ambient: 0.3215397599, temperature_k: 3433.471856, direction: [0.4224554267, -0.1984167719, 0.8843993425]}
objects:
  - {id: o1, type: green_block, xyz: [1.285005205, 0.09924901044, 0.72], yaw_deg: 56.44707274}
  - {id: o2, type: blue_block, xyz: [1.320087089, 0.1521457237, 0.72], yaw_deg: 56.44707274}
  - {id: o3, type: blue_block, xyz: [1.302546147, 0.1256973671, 0.78], yaw_deg: 56.44707274}
steps:
  - {observe: 15}
expect:
  - {at: end, holds: ["clear(o3)", "near(o1,o2)", "on(o3,o1)", "on(o3,o2)", "on_table(o1)", "on_table(o2)", "stable(o3,o1)", "stable(o3,o2)"]}
