# Spherical convex mirror (Pioneer 1 style, book 4.5.8 / Example 10.4): radius 50 mm, pinhole
# 200 mm below the centre looking up, 9 mm lens, 10 um pixels, mirror cap radius 45 mm.
# Not single-viewpoint: rendered by tracing each pixel's ray off the sphere.
type: omni_camera
description: spherical-mirror omnidirectional camera (non-central)
rate_hz: 10
width: 640
height: 480
mirror: {shape: spherical, radius_m: 0.05, distance_m: 0.20, l_f_m: 0.009, t_pixel_m: 1.0e-5, r_top_m: 0.045}
camera_radius_m: 0.015
supersample: 1
bearings: {mode: analytic, sigma_deg: 0.5}
