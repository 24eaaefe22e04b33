# Regression: a flat dark box (20 x 15 x 5 cm) on a smaller white box whose top it hides,
# on a wide yellow one. LINE-MOD matched the black box's template (20 x 15 x 10 cm) on the
# flat box, and its box, set down on the yellow top, passed: there was room for it above
# the table, and the room above the white box was never asked. The white box vanished into
# the match, and neither on(mid,base) nor on(top,mid) was believed. It held once a model
# had to fit between its highest point and the top that segmentation saw its segment
# stand on. (A real recording showed the same: a 5 cm printed box on a stack, typed as the
# black box.)
name: flat_box_on_a_box_it_hides
seed: 3
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: base, type: unknown_box, size: [0.20, 0.20, 0.06], colour: [220, 190, 60], xyz: [1.05, 0.0, 0.72], yaw_deg: 20}
  - {id: mid, type: unknown_box, size: [0.12, 0.13, 0.05], colour: [235, 235, 230], on: base}
  - {id: top, type: unknown_box, size: [0.20, 0.15, 0.05], colour: [30, 30, 30], on: mid}
steps:
  - observe: 15
expect:
  - {at: end, holds: ["on(mid,base)", "on(top,mid)", "on_table(base)"]}
