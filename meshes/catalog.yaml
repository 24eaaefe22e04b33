# Object catalog: every type a scene may use. Sizes are the mesh's bounding box (m).
# The PLY meshes are written by tools/make_meshes (`make_meshes meshes/`): object frame z up,
# origin at the centre of the bottom face, metres, normals and vertex colours.
# Masses (kg) and friction coefficients are those of the real objects: wooden blocks,
# hollow plastic toys (the paper's Fig. 9 pins and balls), an inflatable beach ball and
# paper boxes. rolling_friction (m) is optional; round objects have it.
types:
  red_block:    {mesh: red_block.ply, colour: red, size: [0.06, 0.06, 0.06], mass: 0.15, friction: 0.6}
  green_block:  {mesh: green_block.ply, colour: green, size: [0.06, 0.06, 0.06], mass: 0.15, friction: 0.6}
  blue_block:   {mesh: blue_block.ply, colour: blue, size: [0.06, 0.06, 0.06], mass: 0.15, friction: 0.6}
  yellow_block: {mesh: yellow_block.ply, colour: yellow, size: [0.06, 0.06, 0.06], mass: 0.15, friction: 0.6}
  blue_pin:     {mesh: blue_pin.ply, colour: blue, size: [0.09, 0.09, 0.30], mass: 0.12, friction: 0.5}
  red_pin:      {mesh: red_pin.ply, colour: red, size: [0.09, 0.09, 0.30], mass: 0.12, friction: 0.5}
  purple_ball:  {mesh: purple_ball.ply, colour: purple, size: [0.10, 0.10, 0.097], mass: 0.05, friction: 0.7, rolling_friction: 0.005}
  pink_ball:    {mesh: pink_ball.ply, colour: pink, size: [0.10, 0.10, 0.097], mass: 0.05, friction: 0.7, rolling_friction: 0.005}
  beach_ball:   {mesh: beach_ball.ply, colour: multi, size: [0.40, 0.40, 0.39], mass: 0.2, friction: 0.8, rolling_friction: 0.01}
  black_box:    {mesh: black_box.ply, colour: black, size: [0.20, 0.15, 0.10], mass: 0.1, friction: 0.5}
  striped_box:  {mesh: striped_box.ply, colour: striped, size: [0.30, 0.20, 0.15], mass: 0.2, friction: 0.5}
  unknown_box:  {mesh: unit_box.ply, colour: null, size: null, density: 300, friction: 0.6}
  unknown_cylinder: {mesh: unit_cylinder.ply, colour: null, size: null, density: 300, friction: 0.6}
