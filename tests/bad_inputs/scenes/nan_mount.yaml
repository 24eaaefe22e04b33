# expect: :7: 'pitch_deg' must be a finite number
name: bad
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.05], pitch_deg: .nan}
objects:
  - {id: a, type: red_block, xyz: [1.15, 0.0, 0.72]}
