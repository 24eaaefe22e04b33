# expect: :7: object 'b' starts inside object 'a'
name: bad
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: red_block, xyz: [1.15, 0.0, 0.72]}
  - {id: b, type: blue_block, xyz: [1.17, 0.01, 0.72]}
