# A small pinhole camera looking straight down (mount it with rpy_deg [0, 90, 0]) whose reading is
# the painted line's (rho, theta) in the book's normalised ground image (9.7, 9.81): rho = mu x the
# line's distance to the left, mu = l_f / h (l_f = 1), theta its direction in the body frame.
# Pixel noise: variance 2 px^2 per pixel (book N12).
type: pinhole_feature_camera
description: downward pinhole camera reading a floor line's (rho, theta)
rate_hz: 20
latency_s: 0.0
width: 120
height: 90
fx: 110.0
features: {kind: ground_line, colors: [[0.1, 0.15, 0.6]], min_pixels: 30}
noise: {variance_px2: 2.0}
