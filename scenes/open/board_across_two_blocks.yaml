# Open: near(a,b) is believed in some frames, the last among them. The board hides the
# red block's top and the green one most of its front: about 100 points of it are seen,
# and their walls give its yaw 0.1-0.3 rad off (true: 0). Its world box then grows by
# about 1 cm, which eq. 9 needs to call two blocks 7 cm apart near. The expectations
# below (the once-failing on(c,b)) hold; tests/tools/eval_test.cpp checks them.
# Regression: an unknown board across two blocks 7 cm apart. Besides the single-support
# rule, a block template matched unverified on the grey board's top took the board's type
# and shrank its box to the block's, losing on(c,b): a match whose model shares volume with
# a segment it cannot fill is a view of part of that segment's object, not the object.
name: board_across_two_blocks
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: red_block, xyz: [1.25, -0.065, 0.72]}
  - {id: b, type: blue_block, xyz: [1.25, 0.065, 0.72]}
  - {id: c, type: unknown_box, size: [0.06, 0.13, 0.03], colour: [200, 200, 200], xyz: [1.25, 0.0, 0.78]}
  - {id: d, type: green_block, xyz: [1.15, -0.03, 0.72]}
steps:
  - {observe: 15}
expect:
  - {at: end, holds: ["on(c,a)", "on(c,b)", "stable(c,a)", "stable(c,b)", "clear(c)"]}
