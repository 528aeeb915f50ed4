# A pinhole camera with a horizontal field of view of exactly +-30 deg (book N5: psi~ = pi/6;
# fx = 80 / tan 30 deg = 138.56 px on a 160 px wide image), looking along the robot's x axis, whose
# reading is the 1-D feature f = l_f y / x (9.17, l_f = 1) of an orange landmark's blob: the
# landmark's bearing is psi = atan(f).  Pixel noise: variance 2 px^2 (N12).
type: pinhole_feature_camera
description: pinhole camera (+-30 deg) reading a landmark's bearing feature f = y / x
rate_hz: 10
width: 160
height: 40
fx: 138.5640646055102
features: {kind: bearings, colors: [[1.0, 0.5, 0.0]], min_pixels: 2}
noise: {variance_px2: 2.0}
