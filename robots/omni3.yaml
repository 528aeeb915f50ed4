# Three-wheel omnidirectional robot, book layout (2.73): drive directions 0, 120, 240 deg.
# Wheel radius and wheel-to-centre distance D of the Watanabe robot (Sec 5.7, T7).
model: omni3
geometry: {wheel_radius_m: 0.0245, wheel_distance_m: 0.178, layout: book}
footprint: {shape: circle, radius_m: 0.21, height_m: 0.2}
limits: {wheel_speed_rad_s: 40, wheel_accel_rad_s2: 80}
