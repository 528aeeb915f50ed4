# C9 (Sec 6.3.2): dynamic feedback linearization on the dynamic diff drive, a waypoint spline.
name: c9_dynamic_linearization
world: calibration
robot: {model: diff_drive_dynamic, geometry: {wheel_radius_m: 0.05, half_track_m: 0.2, mass_kg: 10.0, inertia_kg_m2: 2.0, c1_N_s: 0.5, c2_N_m_s: 0.05}, footprint: {shape: circle, radius_m: 0.2, height_m: 0.2}}
start_pose: [-3.0, -1.0, 0.0]
duration_s: 16
seed: 1
physics_rate_hz: 200
feedback: estimate
estimator: {type: truth}
controller: {type: dynamic_linearization, rate_hz: 100, K0: 8.0, K1: 12.0, K2: 6.0}
reference: {type: spline, waypoints: [[-3.0, -1.0], [-1.0, 0.0], [1.0, -0.5], [3.0, 0.5]], speed_m_s: 0.5, ramp_s: 2.0}
