# Pioneer-3DX-like differential drive: 195 mm wheels, 330 mm track (a = half track),
# body 455 x 381 mm, about 237 mm tall.  Top speed about 1.2 m/s (12.3 rad/s at the wheel);
# the acceleration limit (about 2 m/s^2 at the rim) is a typical firmware setting.
model: diff_drive
geometry: {wheel_radius_m: 0.0975, half_track_m: 0.165}
footprint: {shape: box, length_m: 0.455, width_m: 0.381, height_m: 0.237, offset_x_m: 0.0}
limits: {wheel_speed_rad_s: 12.3, wheel_accel_rad_s2: 20}
