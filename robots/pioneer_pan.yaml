# The Pioneer-3DX-like differential drive of robots/pioneer.yaml carrying a pan camera (book
# Fig. 9.4, Example 9.1 / Sec 9.5.1): state (x, y, phi, psi), input (v, omega, omega_psi).  The
# camera's pan axis and arm are set where the camera is mounted (a feature camera's `pan`).
model: diff_drive_pan
geometry: {wheel_radius_m: 0.0975, half_track_m: 0.165}
footprint: {shape: box, length_m: 0.455, width_m: 0.381, height_m: 0.237, offset_x_m: 0.0}
limits: {wheel_speed_rad_s: 12.3, wheel_accel_rad_s2: 20}
