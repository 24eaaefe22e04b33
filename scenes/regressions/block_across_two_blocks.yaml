# Regression: an object resting on two (the hunt's missing-on-blue_block_on2-blue_block).
# A blue block across a yellow and a blue block 1 cm apart: eq. 6 holds for both pairs, and
# the KB once kept only one of them ("each object on at most one other"), flickering
# between the two. Now on is pairwise, and stable asks whether the block's centre lies over
# the hull of both contacts (eq. 8 of either pair alone says half of it overhangs).
name: block_across_two_blocks
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: yellow_block, xyz: [1.25, -0.035, 0.72]}
  - {id: b, type: blue_block, xyz: [1.25, 0.035, 0.72]}
  - {id: c, type: blue_block, xyz: [1.25, 0.0, 0.78]}
steps:
  - {observe: 15}
expect:
  - {at: end, holds: ["on(c,a)", "on(c,b)", "stable(c,a)", "stable(c,b)", "clear(c)", "on_table(a)", "on_table(b)"]}
