# Regression: a block on a thin unknown plate (the hunt's missing-on-red_block-unknown_box_thin).
# A red block on a 16 x 16 x 2 cm plate: on(r,p) and on_table(p).
name: block_on_thin_plate
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: p, type: unknown_box, size: [0.16, 0.16, 0.02], colour: [180, 180, 180], xyz: [1.25, 0.0, 0.72]}
  - {id: r, type: red_block, on: p}
steps:
  - {observe: 15}
expect:
  - {at: end, holds: ["on(r,p)", "stable(r,p)", "on_table(p)", "clear(r)"]}
