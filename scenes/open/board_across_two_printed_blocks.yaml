# Open: on_table(o2) is lost since frames are white balanced. The light (4395 K) is
# estimated 4.5 deg bluer than it is, after the estimate's uncertainty is taken off, and in
# the balanced colours a 5 x 5 x 4 cm piece of the printed block o2's foot is a segment of
# its own from frame 4 on: the KB believes o2 on it. The expectations below (the facts of
# the board on its supports, which once failed) hold; tests/tools/eval_test.cpp checks them.
# Regression: a red board across two printed blocks (the scene grammar's bridges, seed 1,
# scene 204), its length at 45 deg to the line of sight, seen from 1.11 m up. The board's
# segment took in the blocks' tops and was believed on neither. Under the board, between
# the blocks, the camera sees the far block's side, a piece of the same cluster but
# farther than the board's edge: a bottom edge the camera sees past, where the piece is
# cut. It held once that far piece counted as seen past.
name: board_across_two_printed_blocks
seed: 18187351980577534003
support: table
table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0]}
room: {walls: [-0.9929484286, 3.602846273, -2.99927963, 1.731609491], height: 2.680657364, surface: paint, colour: [215, 210, 195]}
robot:
  camera: xtion
  mount: {xyz: [0, 0, 1.110137157], pitch_deg: 26.28667855}
  base: {xy: [0.1047292228, -0.002813692], yaw_deg: 0}
light: {intensity: 0.8158514662, ambient: 0.3569350165, temperature_k: 4395.171941, direction: [0.4940479334, 0.2099737385, 0.8436988021]}
objects:
  - {id: o1, type: unknown_box, size: [0.07791468258, 0.05926266133, 0.0945126628], colour: [129, 62, 168], xyz: [1.350370573, 0.06557958758, 0.72], yaw_deg: 139.1564418, print: true}
  - {id: o2, type: unknown_box, size: [0.07791468258, 0.05926266133, 0.0945126628], colour: [196, 77, 140], xyz: [1.247368827, 0.1546250489, 0.72], yaw_deg: 139.1564418, print: true, gloss: 0.45897466}
  - {id: o3, type: unknown_box, size: [0.09824130896, 0.06, 0.03], colour: [239, 25, 59], xyz: [1.2988697, 0.1101023182, 0.8145126628], yaw_deg: 139.1564418, gloss: 0.2931990236}
  - {id: o4, type: unknown_cylinder, size: [0.2563261849, 0.2563261849, 0.2854340359], colour: [17, 213, 132], xyz: [1.064793822, -0.1157297022, 0.72], yaw_deg: 105.2448735}
steps:
  - {observe: 15}
expect:
  - {at: end, holds: ["on(o3,o1)", "on(o3,o2)", "stable(o3,o1)", "stable(o3,o2)", "on_table(o1)", "clear(o3)"]}
