# Front-wheel-drive car-like robot (book (2.56a)); same body as car.yaml.
model: car_front
geometry: {wheel_radius_m: 0.06, wheelbase_m: 0.5}
footprint: {shape: box, length_m: 0.75, width_m: 0.45, height_m: 0.25, offset_x_m: 0.25}
limits: {wheel_speed_rad_s: 50, wheel_accel_rad_s2: 60, steer_angle_deg: 35, steer_rate_deg_s: 60}
