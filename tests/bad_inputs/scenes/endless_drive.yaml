# expect: :8: step 'drive' (m) must be a finite number from -20 to 20
name: bad
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: red_block, xyz: [1.2, 0, 0.72]}
steps:
  - drive: 1e9
