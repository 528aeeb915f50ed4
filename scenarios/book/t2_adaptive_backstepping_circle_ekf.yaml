# T2 (Example 7.1, L14620): adaptive backstepping (C17b, corrected 7.77), beta1 = beta2 = 0.5
# (m r = 2, I r/(2a) = 2 with the book's yaw gain), gamma1 = gamma2 = 10, K4 = K5 = 100.
# K1..K3 are not given in the book: K = (3, 5, 2) reproduces its reaching times.
# The circle case: unit circle about (0, 0), desired start (1, 0, pi/2), robot at (0, 0, 0); reaching time 1.5 s.
# Estimate-fed twin of t2_adaptive_backstepping_circle.yaml (--set feedback=truth for the truth-fed run, same seed):
# an EKF from encoder odometry and the 4 ceiling beacons, shifted by (-0.5, -1.5) from the book
# (robot and circle centre at (-0.5, -1.5)) where three or four beacons are in sight.
# Two settings differ from the truth-fed file, both needed by the K4 = K5 = 100 velocity loop:
# the encoders are read at the control rate (500 Hz; at their file's 50 Hz the 20 ms-old wheel
# speeds make the loop unstable at once: a collision after 0.17 s), and the estimates theta^ are
# projected onto [0.01, 4] (true 1/beta = 2) instead of [0.01, 10]: the adaptation (7.77) pumps
# theta^ up on the noisy v~, omega~ and at theta^ = 10 the loop gain (500 /s) is too stiff for
# sampled, quantized wheel speeds (a collision after 0.61 s).  Truth-fed, theta_max = 4 changes
# the reaching time by less than 0.01 s.
name: t2_adaptive_backstepping_circle_ekf
world: calibration
robot: {model: diff_drive_dynamic, geometry: {wheel_radius_m: 0.1, half_track_m: 0.25, mass_kg: 20.0, inertia_kg_m2: 10.0},
        footprint: {shape: circle, radius_m: 0.15, height_m: 0.2}}
start_pose: [-0.5, -1.5, 0.0]
duration_s: 15
seed: 1
physics_rate_hz: 500
feedback: estimate
estimator: estimators/ekf_odometry_beacons_calibration.yaml
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml, rate_hz: 500}
  beacons: {spec: sensors/beacon_ultrasonic.yaml, mount: {xyz: [0, 0, 0.15]}}
controller: {type: adaptive_backstepping, rate_hz: 500, K1: 3, K2: 5, K3: 2, K4: 100, K5: 100, gamma1: 10, gamma2: 10, theta_max: 4}
reference: {type: circle, center: [-0.5, -1.5], radius_m: 1.0, speed_m_s: 0.5}
