# 640 x 480 pinhole camera (book 10.77: lambda_u = lambda_v = l_f / pixel size = 3.6 mm / 5.6 um
# = 642.9 px, principal point at the image centre), mild barrel distortion (OpenCV k1 k2 p1 p2 k3).
# Sensor frame: x = optical axis, y left, z up (tilt it with the mount's pitch, + = down).
type: pinhole_camera
description: VGA pinhole camera, 3.6 mm lens, ~53 deg horizontal field of view
rate_hz: 10
width: 640
height: 480
l_f_m: 0.0036
pixel_size_m: 5.6e-6
distortion: [-0.05, 0.01, 0.0, 0.0, 0.0]
supersample: 1
bearings: {mode: analytic, sigma_deg: 0.2}
