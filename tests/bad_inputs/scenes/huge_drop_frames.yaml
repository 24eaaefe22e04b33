# expect: :8: step 'drop_frames' must be a finite number from 1 to 10000
name: bad
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: red_block, xyz: [1.15, 0.0, 0.72]}
steps:
  - drop_frames: 100000000
