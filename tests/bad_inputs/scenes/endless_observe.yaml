# expect: :8: step 'observe': 'observe' must be a finite number from 0 to 10000
name: bad
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: red_block, xyz: [1.2, 0, 0.72]}
steps:
  - observe: 1000000000
