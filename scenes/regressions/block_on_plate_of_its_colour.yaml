# Regression: a red block on a red 16 x 16 x 2 cm plate. Segmentation finds the plate, but
# the KB joined it to the block: their centres are 4 cm apart, within the association's
# 5 cm, though one lies on the other. Near centres now join only boxes in one layer, and a
# thin remainder of a segment is a skin of a recognised face only when it lies along it.
name: block_on_plate_of_its_colour
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: p, type: unknown_box, size: [0.16, 0.16, 0.02], colour: [200, 60, 40], xyz: [1.25, 0.0, 0.72]}
  - {id: r, type: red_block, on: p}
steps:
  - {observe: 15}
expect:
  - {at: end, holds: ["on(r,p)", "stable(r,p)", "on_table(p)", "clear(r)"]}
