# Hyperbolic-mirror omnidirectional camera designed with book Example 4.1 (4.1)-(4.4): an 8 mm
# lens with 10 um pixels, mirror rim radius 30 mm imaged at 240 px, p/q = 1.2
# -> h = 100 mm, p = 37.106 mm, q = 30.921 mm, alpha_max = 96.464 deg (vision.md §2.2).
# Sensor frame: origin at the mirror focus F_m (place it with the mount), z up the mirror axis.
# Image: robot forward at the top, robot left on the right (camera looks up at the mirror).
type: omni_camera
description: hyperbolic catadioptric camera of book Example 4.1 (derived design numbers)
rate_hz: 10
width: 640
height: 480
mirror:
  shape: hyperbolic
  design: {l_f_m: 0.008, r_top_m: 0.030, r_pixel: 240, t_pixel_m: 1.0e-5, p_over_q: 1.2}
camera_radius_m: 0.012
supersample: 1
bearings: {mode: analytic, sigma_deg: 0.5}
