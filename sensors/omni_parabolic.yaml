# Paraboloidal mirror (book 9.111, latus rectum 4a = 40 mm) with an orthographic (telecentric)
# camera; rim radius 24 mm imaged at 230 px -> the view reaches 10.4 deg above the horizon.
type: omni_camera
description: paracatadioptric camera (parabolic mirror + orthographic lens)
rate_hz: 10
width: 640
height: 480
mirror: {shape: parabolic, a_m: 0.010, r_top_m: 0.024, r_pixel: 230}
camera_radius_m: 0.006
supersample: 1
bearings: {mode: analytic, sigma_deg: 0.5}
