# expect: :3: 'seed' must be a whole number from 0 to 18446744073709551615, got '-1'
name: bad
seed: -1
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: red_block, xyz: [1.15, 0.0, 0.72]}
