# The hyperbolic omnidirectional camera of book Example 4.1 (4 mm lens, rim at 190 px) with a
# virtual pan/tilt perspective view (96 x 72 px, focal 180 px) kept on a four-mark square target
# (book 9.9.3); the reading is the four corners in that view.  The visual loop runs at 33 ms and the
# tracker's corners carry pixel noise of variance 2 px^2 (book N10, N12).
type: omni_feature_camera
description: omni camera, four square corners on a virtual perspective view
rate_hz: 30.303030303030305
latency_s: 0.0
width: 400
height: 400
mirror:
  shape: hyperbolic
  design: {l_f_m: 0.004, r_top_m: 0.030, r_pixel: 190, t_pixel_m: 1.0e-5, p_over_q: 1.2}
features:
  kind: square_corners
  colors: [[0.9, 0.1, 0.1], [0.1, 0.8, 0.1], [0.85, 0.85, 0.1], [0.85, 0.1, 0.85]]
  min_pixels: 2
  view: {width: 96, height: 72, focal_px: 180.0, pan_deg: 60.0, tilt_deg: 0.0}
  window: true             # render only the part of the omni image the view reads
noise: {variance_px2: 2.0}
