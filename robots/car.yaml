# Rear-wheel-drive car-like robot (book (2.52)); Q = rear-axle midpoint, D = wheelbase.
# A 1:5-scale car; the box centre sits half a wheelbase ahead of the rear axle.
model: car_rear
geometry: {wheel_radius_m: 0.06, wheelbase_m: 0.5, half_track_m: 0.18}
footprint: {shape: box, length_m: 0.75, width_m: 0.45, height_m: 0.25, offset_x_m: 0.25}
limits: {wheel_speed_rad_s: 50, wheel_accel_rad_s2: 60, steer_angle_deg: 35, steer_rate_deg_s: 60}
