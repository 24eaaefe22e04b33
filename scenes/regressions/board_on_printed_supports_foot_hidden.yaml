# Regression: a printed board across two printed supports (the scene grammar's bridges,
# seed 1, scene 114), seen from 1.49 m up. Segmentation saw the board resting on both in
# most frames; in a few the noise hid its underside and its bottom was taken down to the
# table (a guess), and in others the board and a support were one segment. Fused as any
# detection, the last frame's guess grew the board down through its supports and it was
# believed on neither. It held once a guessed bottom weighed little against a seen foot.
name: board_on_printed_supports_foot_hidden
seed: 17457715405373716715
support: table
table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.49228765], pitch_deg: 37.47270814}
  base: {xy: [-0.1041615234, 0.03302994826], yaw_deg: 0}
light: {intensity: 1.1516258, ambient: 0.5038362876, temperature_k: 4163.489507, direction: [-0.5665406576, -0.03688922032, 0.8232076705]}
objects:
  - {id: o1, type: unknown_box, size: [0.0405753468, 0.04629935179, 0.1181256563], colour: [72, 190, 102], xyz: [1.182960405, -0.002875090939, 0.72], yaw_deg: 56.05634969, print: true}
  - {id: o2, type: unknown_box, size: [0.0405753468, 0.04629935179, 0.1181256563], colour: [87, 225, 147], xyz: [1.231294227, 0.06893498746, 0.72], yaw_deg: 56.05634969, print: true}
  - {id: o3, type: unknown_box, size: [0.08598587834, 0.06, 0.03], colour: [122, 56, 153], xyz: [1.207127316, 0.03302994826, 0.8381256563], yaw_deg: 56.05634969, print: true}
steps:
  - {observe: 15}
expect:
  - {at: end, holds: ["on(o3,o1)", "on(o3,o2)", "stable(o3,o1)", "stable(o3,o2)", "on_table(o1)", "on_table(o2)", "clear(o3)"]}
