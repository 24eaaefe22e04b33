# expect: :6: object 'a': 'print' is for unknown_box
name: bad
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: red_block, xyz: [1.15, 0.0, 0.72], print: true}
