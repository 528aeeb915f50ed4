# T2 (Example 7.1, L14620): adaptive backstepping (C17b, corrected 7.77), beta1 = beta2 = 0.5
# (m r = 2, I r/(2a) = 2 with the book's yaw gain), gamma1 = gamma2 = 10, K4 = K5 = 100.
# K1..K3 are not given in the book: K = (3, 5, 2) reproduces its reaching times.
# The line case, shifted by (-1, -1): the book has x_d = 0.5 t, y_d = 0.5 t and the robot at (1, 0, 0); reaching time 2 s, the robot first backs up.
name: t2_adaptive_backstepping_line
world: calibration
robot: {model: diff_drive_dynamic, geometry: {wheel_radius_m: 0.1, half_track_m: 0.25, mass_kg: 20.0, inertia_kg_m2: 10.0},
        footprint: {shape: circle, radius_m: 0.15, height_m: 0.2}}
start_pose: [0.0, -1.0, 0.0]
duration_s: 6
seed: 1
physics_rate_hz: 500
feedback: estimate
estimator: {type: truth}
controller: {type: adaptive_backstepping, rate_hz: 500, K1: 3, K2: 5, K3: 2, K4: 100, K5: 100, gamma1: 10, gamma2: 10}
reference: {type: line, start: [-1.0, -1.0], heading_deg: 45, speed_m_s: 0.7071067811865476}
