# expect: :8: 'light' must be a finite number
name: bad
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: red_block, xyz: [1.2, 0, 0.72]}
steps:
  - {light: .nan}
