# expect: :6: 'xyz' must be a list of 3 finite numbers
name: bad
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: red_block, xyz: [1.2, .inf, 0.72]}
