# expect: :8: step 'push': 'impulse' must be at most 5 N s
name: bad
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: red_block, xyz: [1.15, 0.0, 0.72]}
steps:
  - {push: a, impulse: [1e6, 0, 0]}
