# expect: :6: 'colour' must be a list of 3 finite numbers
name: bad
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: unknown_box, size: [0.1, 0.1, 0.1], colour: [.nan, 2, 3], xyz: [1.15, 0.0, 0.72]}
