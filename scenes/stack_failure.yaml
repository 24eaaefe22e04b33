# The paper's Fig. 1 plan with a failing last action: stack b on c, then a on b with a
# 4.5 cm offset, so a's centre of mass is 1.5 cm past b's edge and a falls. The run records
# the KB's symbolic state at the failure (paper eq. 1):
#   holding(a) ^ clear(b) ^ on_table(c) ^ on(b,c) => StackFailure
# and after the fall the KB must agree with truth again.
name: stack_failure
seed: 11
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
robot:
  camera: xtion
  mount: {xyz: [0.0, 0.0, 1.05], pitch_deg: 20}
  base: {xy: [0.0, 0.0], yaw_deg: 0}
objects:
  - {id: a, type: red_block, xyz: [1.12, -0.18, 0.72]}
  - {id: b, type: green_block, xyz: [1.15, 0.18, 0.72]}
  - {id: c, type: blue_block, xyz: [1.20, 0.0, 0.72]}
steps:
  - observe: 10                                   # S0: all on the table, all clear
  - {pick: b, observe: 5}
  - {stack: b, onto: c, observe: 10}              # S2: on(b,c)
  - {pick: a, observe: 5}                         # S3: holding(a), clear(b), on(b,c), on_table(c)
  - {stack: a, onto: b, offset: [0.0, 0.045]}     # the failing action
  - {wait: 1.5}                                   # a falls; the KB must follow
expect:
  - {after: 1, holds: ["on_table(a)", "on_table(b)", "on_table(c)", "clear(a)", "clear(b)", "clear(c)", "handempty"]}
  - {after: 3, holds: ["on(b,c)", "on_table(c)", "clear(b)", "handempty"], absent: ["on_table(b)", "clear(c)"]}
  - {after: 4, holds: ["holding(a)", "clear(b)", "on_table(c)", "on(b,c)"], absent: ["handempty"]}
  - {after: 5, failed: [StackFailure]}
  - {at: end, holds: ["on(b,c)", "on_table(c)", "clear(b)", "on_table(a)", "clear(a)", "handempty"], absent: ["on(a,b)", "holding(a)"]}
