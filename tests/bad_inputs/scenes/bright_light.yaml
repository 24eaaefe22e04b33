# expect: :5: 'light' 'intensity' must be a finite number from 0 to 10
name: bad
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
light: {intensity: 1e9}
objects:
  - {id: a, type: red_block, xyz: [1.2, 0, 0.72]}
