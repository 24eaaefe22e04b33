# expect: :5: object 'a' starts below the ground
name: bad
support: ground
objects:
  - {id: a, type: red_block, xyz: [1.15, 0.0, -0.2]}
