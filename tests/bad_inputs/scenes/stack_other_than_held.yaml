# expect: :11: step 'stack: b' needs the robot to hold 'b', and the steps before leave it holding 'a'
name: bad
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: red_block, xyz: [1.15, -0.1, 0.72]}
  - {id: b, type: blue_block, xyz: [1.15, 0.1, 0.72]}
  - {id: c, type: green_block, xyz: [1.3, 0.0, 0.72]}
steps:
  - pick: a
  - {stack: b, onto: c}
