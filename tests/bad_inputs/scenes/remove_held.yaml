# expect: :9: step 'remove: a': the robot holds 'a' at this step
name: bad
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: red_block, xyz: [1.15, -0.1, 0.72]}
steps:
  - pick: a
  - remove: a
