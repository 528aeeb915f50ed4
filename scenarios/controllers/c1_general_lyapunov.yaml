# C1, Remark 2 (Sec 5.4.1, (5.58c-e)): the generalized Lyapunov tracker, V = K_p P^mu + K_q (1 - cos phi~),
# P = x~^2 + y~^2, with the corrected sign of (5.58d); K_p = 1, K_q = 2, mu = 1.5, F = G = 1.
# A unit circle at 0.5 m/s about the room centre from an offset start (0.6, -0.5, 57.3 deg): V
# is non-increasing; with mu > 1 the y~ gain (2 K_p / K_q) mu P^(mu-1) v_d fades as P -> 0, so
# the cross-track error settles slower than the heading.
name: c1_general_lyapunov
world: calibration
# Unlimited wheels (robots/diff_drive.yaml's 40 rad/s^2 would hold the start back and V rise): V' <= 0
# is the book's claim for the unsaturated law.
robot: {model: diff_drive, geometry: {wheel_radius_m: 0.05, half_track_m: 0.15}, footprint: {shape: circle, radius_m: 0.2, height_m: 0.15}}
start_pose: [0.6, -0.5, 57.29577951308232]
duration_s: 10
seed: 1
physics_rate_hz: 100
feedback: estimate
estimator: {type: truth}
controller: {type: lyapunov_tracking_general, rate_hz: 100, K_p: 1.0, K_q: 2.0, mu: 1.5}
reference: {type: circle, center: [0.0, 0.0], radius_m: 1.0, speed_m_s: 0.5}
