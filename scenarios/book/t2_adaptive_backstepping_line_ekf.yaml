# T2 (Example 7.1, L14620): adaptive backstepping (C17b, corrected 7.77), beta1 = beta2 = 0.5
# (m r = 2, I r/(2a) = 2 with the book's yaw gain), gamma1 = gamma2 = 10, K4 = K5 = 100.
# K1..K3 are not given in the book: K = (3, 5, 2) reproduces its reaching times.
# The line case: the book has x_d = 0.5 t, y_d = 0.5 t and the robot at (1, 0, 0); reaching time 2 s, the robot first backs up.
# Estimate-fed twin of t2_adaptive_backstepping_line.yaml (--set feedback=truth for the truth-fed run, same seed):
# an EKF from encoder odometry and the 4 ceiling beacons, shifted by (-2.5, -3.5) from the book
# (robot (-1.5, -3.5, 0), line from (-2.5, -3.5)) where all four beacons are in sight (the truth-fed
# file's diagonal through the room centre sees two, in line with the path, and drifts sideways).
# Two settings differ from the truth-fed file, both needed by the K4 = K5 = 100 velocity loop:
# the encoders are read at the control rate (500 Hz; at their file's 50 Hz the 20 ms-old wheel
# speeds make the loop unstable at once: a collision after 0.17 s), and the estimates theta^ are
# projected onto [0.01, 4] (true 1/beta = 2) instead of [0.01, 10]: the adaptation (7.77) pumps
# theta^ up on the noisy v~, omega~ and at theta^ = 10 the loop gain (500 /s) is too stiff for
# sampled, quantized wheel speeds (a collision after 0.49 s).  Truth-fed, theta_max = 4 changes
# the reaching time by less than 0.01 s.
name: t2_adaptive_backstepping_line_ekf
world: calibration
robot: {model: diff_drive_dynamic, geometry: {wheel_radius_m: 0.1, half_track_m: 0.25, mass_kg: 20.0, inertia_kg_m2: 10.0},
        footprint: {shape: circle, radius_m: 0.15, height_m: 0.2}}
start_pose: [-1.5, -3.5, 0.0]
duration_s: 6
seed: 1
physics_rate_hz: 500
feedback: estimate
estimator: estimators/ekf_odometry_beacons_calibration.yaml
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml, rate_hz: 500}
  beacons: {spec: sensors/beacon_ultrasonic.yaml, mount: {xyz: [0, 0, 0.15]}}
controller: {type: adaptive_backstepping, rate_hz: 500, K1: 3, K2: 5, K3: 2, K4: 100, K5: 100, gamma1: 10, gamma2: 10, theta_max: 4}
reference: {type: line, start: [-2.5, -3.5], heading_deg: 45, speed_m_s: 0.7071067811865476}
