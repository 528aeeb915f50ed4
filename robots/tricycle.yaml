# Tricycle (book (2.45)): driven + steered front wheel, passive rear wheels, Q = rear-axle midpoint.
model: tricycle
geometry: {wheel_radius_m: 0.1, wheelbase_m: 0.6}
footprint: {shape: box, length_m: 0.85, width_m: 0.55, height_m: 0.4, offset_x_m: 0.3}
limits: {wheel_speed_rad_s: 15, wheel_accel_rad_s2: 20, steer_angle_deg: 60, steer_rate_deg_s: 90}
