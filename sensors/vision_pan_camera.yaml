# A pinhole camera on a pan joint (book Fig. 9.4): +-30 deg horizontal field of view (fx = 320 /
# tan 30 deg = 554.26 px on a 640 px wide image), looking along the turned arm.  Its reading is the
# 1-D feature f = l_f y / x (9.17, l_f = 1, N9) of the three coloured posts D, E, F (red, green,
# blue) of the vision_pan world.  The pan angle is the robot state psi; L2 = 0.11 m (N9) is the
# arm from the pan axis to the camera's centre.  Pixel noise: variance 2 px^2 (N12).
type: pinhole_feature_camera
description: pan camera (+-30 deg) reading the bearing features f = y / x of three posts
rate_hz: 20
width: 640
height: 60
fx: 554.2562584220408
features: {kind: bearings, colors: [[0.9, 0.1, 0.1], [0.1, 0.8, 0.1], [0.1, 0.2, 0.9]], min_pixels: 2}
noise: {variance_px2: 2.0}
pan: {joint: psi, arm_m: 0.11}
