# The Watanabe et al. omni robot (Sec 3.5 / 5.7, T7): wheels at 30, 150, 270 deg,
# drive directions 120, 240, 360 deg (3.75); r = 0.0245 m, D = 0.178 m.
model: omni3
geometry: {wheel_radius_m: 0.0245, wheel_distance_m: 0.178, layout: watanabe}
footprint: {shape: circle, radius_m: 0.21, height_m: 0.2}
limits: {wheel_speed_rad_s: 40, wheel_accel_rad_s2: 80}
