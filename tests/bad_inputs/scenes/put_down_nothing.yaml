# expect: :9: step 'put_down: a' needs the robot to hold 'a', and the steps before leave it holding nothing
name: bad
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: red_block, xyz: [1.15, -0.1, 0.72]}
steps:
  - {observe: 3}
  - put_down: a
