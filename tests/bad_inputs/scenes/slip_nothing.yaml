# expect: :8: step 'slip: a' needs the robot to hold 'a'
name: bad
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: red_block, xyz: [1.15, -0.1, 0.72]}
steps:
  - slip: a
