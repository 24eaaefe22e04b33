# expect: :8: step 'turn' (deg) must be a finite number from -720 to 720
name: bad
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: red_block, xyz: [1.2, 0, 0.72]}
steps:
  - turn_deg: 1e12
