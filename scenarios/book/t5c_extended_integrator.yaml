# T5c (Sec 13.5, 6.130b): the dynamic law C15 with the corrected s3, k1 = 1.5, k2 = 9 (violates
# (6.134): a warning at load), m = 10 kg, I = 2 kg m^2, r = 0.03 m, 2a = 0.06 m, dt = 0.01 s.
# Shifted by (+1, -1.5) like t5b.  The book starts with v = -1 m/s, omega = 1 rad/s (start_velocity).
name: t5c_extended_integrator
world: calibration
robot: {model: diff_drive_dynamic, geometry: {wheel_radius_m: 0.03, half_track_m: 0.03, mass_kg: 10.0, inertia_kg_m2: 2.0},
        footprint: {shape: circle, radius_m: 0.15, height_m: 0.2}}
start_pose: [-0.5, 2.5, -131.78029288008658]
start_velocity: [-1.0, 1.0]
duration_s: 12
seed: 1
physics_rate_hz: 100
feedback: estimate
estimator: {type: truth}
controller: {type: extended_integrator_manifold, rate_hz: 100, k1: 1.5, k2: 9.0}
reference: {type: goal, pose: [1.0, -1.5, 0.0]}
