# A forward pinhole camera (480 x 400 px, fx = 400 px) reading a leader's pattern of four marks on
# a square of side 0.30 m (book 9.5.3): [l, varphi, phi] by (9.59)-(9.61).  Mark colours as seen
# from behind: lower left, lower right, upper right, upper left.  Pixel noise 2 px^2 (N12).
type: pinhole_feature_camera
description: pinhole camera reading a four-mark pattern's distance, bearing and orientation
rate_hz: 10
width: 480
height: 400
fx: 400.0
features:
  kind: leader_pattern
  side_m: 0.30
  colors: [[0.9, 0.1, 0.1], [0.1, 0.8, 0.1], [0.85, 0.85, 0.1], [0.85, 0.1, 0.85]]
  min_pixels: 2
noise: {variance_px2: 2.0}
