# Camera presets of the simulated RGB-D sensor. A scene names one (`robot: {camera: xtion}`)
# or overrides any field of one:
#   robot: {camera: {preset: xtion, max_range_m: 4.0, noise: {axial: false}}}
# Fields (every one optional in an override):
#   width, height            image size (px)
#   hfov_deg, vfov_deg       full fields of view; give these or fx, fy, cx, cy (pinhole, px)
#   min_range_m, max_range_m valid depth range: no reading outside it (noise: range)
#   rate_hz                  frame rate
#   depth: {...}             constants of the depth model (sim/include/scenecheck/sim/sensor.h)
#   colour: {...}            constants of the colour noise
#   noise: {...}             switches, one per effect; `noise: false` turns every one off
#                            (range included), `noise: true` turns every one on
presets:
  # Asus Xtion Pro Live (the paper's sensor), a Kinect-v1-class structured-light camera.
  xtion:
    width: 640
    height: 480
    hfov_deg: 58
    vfov_deg: 45
    min_range_m: 0.8
    max_range_m: 3.5
    rate_hz: 30
    depth:
      baseline_m: 0.075          # projector to IR camera
      disparity_focal_px: 580    # IR camera focal length
      disparity_step_px: 0.125   # 1/8 px disparity: 2.9 mm depth step at 1 m, growing with z^2
      axial_sigma_a_m: 0.0012    # sigma_z = a + b (z - z0)^2 (Nguyen et al. 2012)
      axial_sigma_b_per_m: 0.0019
      axial_sigma_z0_m: 0.4
      lateral_sigma_px: 0.8
      edge_disparity_px: 0.5     # a jump this large between neighbours is an edge
      max_incidence_deg: 80      # rays more oblique than this give no reading
    colour:
      read_sigma: 1.5            # grey levels
      shot_gain: 0.02            # grey levels^2 per grey level
    noise:
      range: true
      quantisation: true
      axial: true
      lateral: true
      silhouettes: true
      shadow: true
      grazing: true
      colour: true

  # Microsoft Kinect (v1): the Xtion's optics and structured light, read from 0.5 m
  # (the near mode of its driver is not modelled).
  kinect_v1:
    width: 640
    height: 480
    hfov_deg: 57
    vfov_deg: 43
    min_range_m: 0.5
    max_range_m: 4.0
    rate_hz: 30
    depth:
      baseline_m: 0.075
      disparity_focal_px: 580
      disparity_step_px: 0.125
      axial_sigma_a_m: 0.0012
      axial_sigma_b_per_m: 0.0019
      axial_sigma_z0_m: 0.4
      lateral_sigma_px: 0.8
      edge_disparity_px: 0.5
      max_incidence_deg: 80
    colour:
      read_sigma: 1.5
      shot_gain: 0.02
    noise:
      range: true
      quantisation: true
      axial: true
      lateral: true
      silhouettes: true
      shadow: true
      grazing: true
      colour: true

  # Intel RealSense D435 at 640 x 480: active stereo with a 50 mm baseline, its depth
  # step a tenth of a pixel of disparity; wider field of view, nearer range.
  realsense_d435:
    width: 640
    height: 480
    hfov_deg: 69
    vfov_deg: 42
    min_range_m: 0.3
    max_range_m: 3.0
    rate_hz: 30
    depth:
      baseline_m: 0.050
      disparity_focal_px: 385
      disparity_step_px: 0.1
      axial_sigma_a_m: 0.0015
      axial_sigma_b_per_m: 0.0040
      axial_sigma_z0_m: 0.3
      lateral_sigma_px: 0.6
      edge_disparity_px: 0.5
      max_incidence_deg: 75
    colour:
      read_sigma: 1.5
      shot_gain: 0.02
    noise:
      range: true
      quantisation: true
      axial: true
      lateral: true
      silhouettes: true
      shadow: true
      grazing: true
      colour: true

  # The same optics with a perfect sensor: exact depth from 0.05 to 10 m, no noise.
  ideal:
    width: 640
    height: 480
    hfov_deg: 58
    vfov_deg: 45
    min_range_m: 0.05
    max_range_m: 10.0
    rate_hz: 30
    noise:
      range: true
      quantisation: false
      axial: false
      lateral: false
      silhouettes: false
      shadow: false
      grazing: false
      colour: false
