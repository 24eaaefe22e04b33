# expect: :5: 'room': 'walls' must be [x_min, x_max, y_min, y_max] with min < max
name: bad
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
room: {walls: [3.0, -1.0, -2.0, 2.0]}
objects:
  - {id: a, type: red_block, xyz: [1.15, 0.0, 0.72]}
