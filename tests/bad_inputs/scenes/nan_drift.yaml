# expect: :8: 'xy' must be a list of 2 finite numbers
name: bad
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: red_block, xyz: [1.15, 0.0, 0.72]}
steps:
  - {odometry_drift: {xy: [.nan, 0]}}
