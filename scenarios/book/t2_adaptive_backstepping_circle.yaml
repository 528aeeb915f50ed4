# T2 (Example 7.1, L14620): adaptive backstepping (C17b, corrected 7.77), beta1 = beta2 = 0.5
# (m r = 2, I r/(2a) = 2 with the book's yaw gain), gamma1 = gamma2 = 10, K4 = K5 = 100.
# K1..K3 are not given in the book: K = (3, 5, 2) reproduces its reaching times.
# The circle case, unshifted: unit circle about (0, 0), desired start (1, 0, pi/2), robot at (0, 0, 0); reaching time 1.5 s.
name: t2_adaptive_backstepping_circle
world: calibration
robot: {model: diff_drive_dynamic, geometry: {wheel_radius_m: 0.1, half_track_m: 0.25, mass_kg: 20.0, inertia_kg_m2: 10.0},
        footprint: {shape: circle, radius_m: 0.15, height_m: 0.2}}
start_pose: [0.0, 0.0, 0.0]
duration_s: 15
seed: 1
physics_rate_hz: 500
feedback: estimate
estimator: {type: truth}
controller: {type: adaptive_backstepping, rate_hz: 500, K1: 3, K2: 5, K3: 2, K4: 100, K5: 100, gamma1: 10, gamma2: 10}
reference: {type: circle, center: [0.0, 0.0], radius_m: 1.0, speed_m_s: 0.5}
