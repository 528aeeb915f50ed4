# T11 (Sec 13.15): the fuzzy tracker's kinematic stage is C1 (8.18) with K1 = K2 = K3 = 5; the 3x3
# Mamdani dynamic stage is out of scope, so the proxy the notes suggest is used: C2 backstepping
# on D = diag(0.3749, 0.3739) (the book's off-diagonal -0.0202 and its Coriolis term are dropped)
# with the viscous friction F = diag(10, 10) (c1 = 10 r, c2 = 10 r/(2a)).  Reference
# v_d = 0.25 - 0.25 cos(2 pi t / 5), omega_d = 0; robot start (0.1, 0.1, 0) before the shift.
# Book: x~ -> 0 at 0.5 s, y~ at 1.0 s, phi~ at 1.2 s, velocity errors at 0.25 s.
# Estimate-fed twin (--set feedback=truth for the truth-fed run, same seed): an EKF from encoder
# odometry (read at the 500 Hz control rate: the torque stage feeds back v, omega) and the 4
# ceiling beacons; shifted by (-1.5, -1): start (-1.4, -0.9, 0), line along y = -1 from x = -1.5,
# where all four beacons are in sight.
name: t11_backstepping_proxy_ekf
world: calibration
robot: {model: diff_drive_dynamic, geometry: {wheel_radius_m: 0.05, half_track_m: 0.2, mass_kg: 0.3749, inertia_kg_m2: 0.3739,
                                               c1_N_s: 0.5, c2_N_m_s: 1.25},
        footprint: {shape: circle, radius_m: 0.15, height_m: 0.2}}
start_pose: [-1.4, -0.9, 0.0]
duration_s: 8
seed: 1
physics_rate_hz: 500
feedback: estimate
estimator: estimators/ekf_odometry_beacons_calibration.yaml
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml, rate_hz: 500}
  beacons: {spec: sensors/beacon_ultrasonic.yaml, mount: {xyz: [0, 0, 0.15]}}
controller: {type: lyapunov_backstepping, rate_hz: 500, K_x: 5.0, K_phi: 5.0, K_y: 5.0, K_a: 7.5, K_b: 7.5}
reference: {type: speed_profile_line, start: [-1.5, -1.0], heading_deg: 0, mean_speed_m_s: 0.25, amplitude_m_s: 0.25, period_s: 5.0}
