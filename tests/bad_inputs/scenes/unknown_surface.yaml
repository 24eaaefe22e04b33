# expect: :4: 'table': unknown surface 'marble', expected one of plain, wood, laminate, tiles, parquet, carpet, paint
name: bad
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0], surface: marble}
objects:
  - {id: a, type: red_block, xyz: [1.15, 0.0, 0.72]}
