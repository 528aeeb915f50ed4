# A parabolic catadioptric camera (240 x 240 px) reading a painted floor line's conic (book 13.7.3):
# [h3, h4, y_c, phi] for a line line_depth_m below the mirror's viewpoint (mount the viewpoint at
# 0.5 m; the line's top is 1 mm above the floor).  Pixel noise: variance 2 px^2 per pixel (N12).
type: omni_feature_camera
description: parabolic omni camera reading a floor line's conic (h3, h4)
rate_hz: 10
latency_s: 0.0
width: 240
height: 240
mirror: {shape: parabolic, a_m: 0.010, r_top_m: 0.024, r_pixel: 115}
features: {kind: line_conic, colors: [[0.1, 0.15, 0.6]], min_pixels: 30, line_depth_m: 0.499}
noise: {variance_px2: 2.0}
