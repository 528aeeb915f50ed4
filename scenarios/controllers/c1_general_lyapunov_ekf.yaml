# C1, Remark 2 (Sec 5.4.1, (5.58c-e)): the generalized Lyapunov tracker, V = K_p P^mu + K_q (1 - cos phi~),
# K_p = 1, K_q = 2, mu = 1.5, F = G = 1, on a unit circle at 0.5 m/s from an offset start.
# Estimate-fed twin of c1_general_lyapunov.yaml (--set feedback=truth for the truth-fed run, same
# seed): an EKF from encoder odometry (100 Hz, the control rate) and the 4 ceiling beacons; shifted
# by (-0.5, -1.5): circle about (-0.5, -1.5), start (0.1, -2.0, 57.3 deg), where all four beacons
# are in sight.
name: c1_general_lyapunov_ekf
world: calibration
# Unlimited wheels (robots/diff_drive.yaml's 40 rad/s^2 would hold the start back and V rise): V' <= 0
# is the book's claim for the unsaturated law.
robot: {model: diff_drive, geometry: {wheel_radius_m: 0.05, half_track_m: 0.15}, footprint: {shape: circle, radius_m: 0.2, height_m: 0.15}}
start_pose: [0.1, -2.0, 57.29577951308232]
duration_s: 10
seed: 1
physics_rate_hz: 100
feedback: estimate
estimator: estimators/ekf_odometry_beacons_calibration.yaml
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml, rate_hz: 100}
  beacons: {spec: sensors/beacon_ultrasonic.yaml, mount: {xyz: [0, 0, 0.15]}}
controller: {type: lyapunov_tracking_general, rate_hz: 100, K_p: 1.0, K_q: 2.0, mu: 1.5}
reference: {type: circle, center: [-0.5, -1.5], radius_m: 1.0, speed_m_s: 0.5}
