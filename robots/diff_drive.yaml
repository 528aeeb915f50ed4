# A generic small differential-drive robot (book Sec 2.3.2). a = HALF the track.
model: diff_drive
geometry: {wheel_radius_m: 0.05, half_track_m: 0.15}
footprint: {shape: circle, radius_m: 0.2, height_m: 0.15, offset_x_m: 0.0}
limits: {wheel_speed_rad_s: 20, wheel_accel_rad_s2: 40}
