# C3 with the corrected computed-torque stage (5.69-5.71) on the dynamic diff drive with friction.
name: c3_computed_torque
world: calibration
robot: {model: diff_drive_dynamic, geometry: {wheel_radius_m: 0.05, half_track_m: 0.2, mass_kg: 10.0, inertia_kg_m2: 2.0, c1_N_s: 0.5, c2_N_m_s: 0.05}, footprint: {shape: circle, radius_m: 0.2, height_m: 0.2}}
start_pose: [0.2, 0.0, 38.66]
duration_s: 40
seed: 1
physics_rate_hz: 200
feedback: estimate
estimator: {type: truth}
controller: {type: point_linearization, rate_hz: 100, c_m: 0.2, K_x: 1.0, K_y: 1.0, K_v: 10.0, K_omega: 10.0}
reference: {type: figure_eight, center: [0.0, 0.0], half_length_m: 2.0, half_width_m: 0.8, period_s: 40}
