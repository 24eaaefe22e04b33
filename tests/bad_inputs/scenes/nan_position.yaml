# expect: :7: 'xyz' must be a list of 3 finite numbers
name: bad
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: b, type: blue_block, xyz: [1.15, 0.1, 0.72]}
  - {id: a, type: red_block, xyz: [.nan, 0, 0.72]}
steps:
  - observe: 2
