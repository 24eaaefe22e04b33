# Regression: a pyramid on the floor seen from a camera 1.59 m up, 40 deg down (the hunt's
# missing-on-red_block_on2-red_block, seed 8): the KB believed nothing at all. The floor,
# 1.8-3.5 m away, was never found as a plane: its height noise (5-8 mm) between cells
# 1.5-3 cm apart read as steeper than a plane may tilt. Flatness now allows for the
# sensor's noise model.
name: pyramid_on_the_floor_from_high_up
seed: 10613027233008969407
support: ground
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.592613457], pitch_deg: 40.75952329}
  base: {xy: [-0.4152386453, 0.05925281631], yaw_deg: 0}
light: {intensity: 0.9629189835, ambient: 0.4212770553, temperature_k: 4874.498908, direction: [0.3, 0.2, 1]}
objects:
  - {id: o1, type: yellow_block, xyz: [1.349130674, 0.09410068691, 0], yaw_deg: -77.93462044}
  - {id: o2, type: red_block, xyz: [1.362961268, 0.02939599972, 0], yaw_deg: -77.93462044}
  - {id: o3, type: red_block, xyz: [1.356045971, 0.06174834331, 0.06], yaw_deg: -77.93462044}
  - {id: o4, type: blue_pin, xyz: [1.013476738, 0.05675728931, 0], yaw_deg: 58.93517898}
steps:
  - {observe: 15}
expect:
  - {at: end, holds: ["on(o3,o1)", "on(o3,o2)", "stable(o3,o1)", "stable(o3,o2)", "on_ground(o1)", "on_ground(o2)", "on_ground(o4)"]}
