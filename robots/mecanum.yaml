# Four mecanum wheels, rollers at +-45 deg (book (2.82)/(2.84)); d1, d2 = |d_cix|, |d_ciy| of (2.80).
model: mecanum
geometry: {wheel_radius_m: 0.05, d1_m: 0.2, d2_m: 0.15}
footprint: {shape: box, length_m: 0.5, width_m: 0.45, height_m: 0.2}
limits: {wheel_speed_rad_s: 30, wheel_accel_rad_s2: 60}
