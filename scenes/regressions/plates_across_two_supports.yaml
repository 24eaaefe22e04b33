# Regression: two plates, each across two supports (the scene grammar's bridges, seed 1,
# scene 66), seen from 1.28 m up, where the sensor's height noise is several millimetres.
# Neither plate was believed on both its supports. It holds since resting and stacking
# allow for that noise and a shaded face keeps its lit face's hue; it still holds with
# any one of these taken away.
name: plates_across_two_supports
seed: 16107603593466138223
support: table
table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.275331272], pitch_deg: 29.72674013}
  base: {xy: [0.08861252096, 0.09397339089], yaw_deg: 0}
light: {intensity: 0.5618694323, ambient: 0.2458178766, temperature_k: 7979.137083, direction: [0.3, 0.2, 1]}
objects:
  - {id: o1, type: green_block, xyz: [0.9952090413, 0.05340716271, 0.72], yaw_deg: 135.537759}
  - {id: o2, type: green_block, xyz: [0.9355775995, 0.111929619, 0.72], yaw_deg: 135.537759}
  - {id: o3, type: unknown_box, size: [0.1261018713, 0.05664224982, 0.03489218708], colour: [65, 22, 74], xyz: [0.9653933204, 0.08266839085, 0.78], yaw_deg: 135.537759}
  - {id: o4, type: unknown_box, size: [0.07085456876, 0.06798472266, 0.05458611512], colour: [112, 80, 253], xyz: [1.07807253, -0.02242180189, 0.72], yaw_deg: -44.79017396}
  - {id: o5, type: unknown_box, size: [0.07085456876, 0.06798472266, 0.05458611512], colour: [85, 26, 48], xyz: [1.175490624, -0.1191289761, 0.72], yaw_deg: -44.79017396}
  - {id: o6, type: unknown_box, size: [0.1064136454, 0.06, 0.03], colour: [250, 88, 18], xyz: [1.126781577, -0.07077538898, 0.7745861151], yaw_deg: -44.79017396}
  - {id: o7, type: unknown_box, size: [0.06407810771, 0.07463914697, 0.07682368227], colour: [87, 93, 174], xyz: [1.228365293, 0.2700271708, 0.72], yaw_deg: 170.0056935}
  - {id: o8, type: green_block, on: o7, offset: [7.259518563e-06, 0.002799145427]}
steps:
  - {observe: 15}
expect:
  - {at: end, holds: ["on(o3,o1)", "on(o3,o2)", "on(o6,o4)", "on(o6,o5)", "stable(o3,o1)", "stable(o6,o5)", "clear(o3)", "clear(o6)"]}
