# T11 (Sec 13.15): the fuzzy tracker's kinematic stage is C1 (8.18) with K1 = K2 = K3 = 5; the 3x3
# Mamdani dynamic stage is out of scope, so the proxy the notes suggest is used: C2 backstepping
# on D = diag(0.3749, 0.3739) (the book's off-diagonal -0.0202 and its Coriolis term are dropped)
# with the viscous friction F = diag(10, 10) (c1 = 10 r, c2 = 10 r/(2a)).  Reference
# v_d = 0.25 - 0.25 cos(2 pi t / 5), omega_d = 0; robot start (0.1, 0.1, 0).
# Book: x~ -> 0 at 0.5 s, y~ at 1.0 s, phi~ at 1.2 s, velocity errors at 0.25 s.
name: t11_backstepping_proxy
world: calibration
robot: {model: diff_drive_dynamic, geometry: {wheel_radius_m: 0.05, half_track_m: 0.2, mass_kg: 0.3749, inertia_kg_m2: 0.3739,
                                               c1_N_s: 0.5, c2_N_m_s: 1.25},
        footprint: {shape: circle, radius_m: 0.15, height_m: 0.2}}
start_pose: [0.1, 0.1, 0.0]
duration_s: 8
seed: 1
physics_rate_hz: 500
feedback: estimate
estimator: {type: truth}
controller: {type: lyapunov_backstepping, rate_hz: 500, K_x: 5.0, K_phi: 5.0, K_y: 5.0, K_a: 7.5, K_b: 7.5}
reference: {type: speed_profile_line, start: [0.0, 0.0], heading_deg: 0, mean_speed_m_s: 0.25, amplitude_m_s: 0.25, period_s: 5.0}
