# T5c (Sec 13.5, 6.130b): the dynamic law C15 with the corrected s3, k1 = 1.5, k2 = 9 (violates
# (6.134): a warning at load), m = 10 kg, I = 2 kg m^2, r = 0.03 m, 2a = 0.06 m, dt = 0.01 s.
# Shifted by (+1, -1.5) like t5b.  The book starts with v = -1 m/s, omega = 1 rad/s (start_velocity).
# Estimate-fed twin (--set feedback=truth for the truth-fed run, same seed): an EKF from encoder
# odometry (100 Hz) with a MEMS gyro driving the heading (with 2a = 0.06 m the wheel-difference
# heading is too coarse: the encoders-only filter diverged at 0.5 s) and the 4 ceiling beacons.
# Only 3.5 s: (6.130b) cannot be run to the goal from an estimate.  Its x1 = phi -> 0 on its own
# (critically damped, -k1 double pole) while u2 holds -k2 s3 / x1; truth-fed s3 decays as e^{-3t},
# faster than x1, but the estimate's s3 carries a floor of about twice its ~1 cm position error,
# so once |phi| < 0.05 the term kicks the robot by m/s^2: from 3.8 s it drives off (at 2 m/s into
# the yellow landmark at 5.3 s in the 12 s run).  Not a bug - the law's singular x1 = 0 is reached
# by design (docs/controllers.md).
name: t5c_extended_integrator_ekf
world: calibration
robot: {model: diff_drive_dynamic, geometry: {wheel_radius_m: 0.03, half_track_m: 0.03, mass_kg: 10.0, inertia_kg_m2: 2.0},
        footprint: {shape: circle, radius_m: 0.15, height_m: 0.2}}
start_pose: [-0.5, 2.5, -131.78029288008658]
start_velocity: [-1.0, 1.0]
duration_s: 3.5
seed: 1
physics_rate_hz: 100
feedback: estimate
estimator: estimators/ekf_odometry_gyro_beacons_calibration.yaml
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml, rate_hz: 100}
  gyro: {spec: sensors/gyro_mems.yaml}
  beacons: {spec: sensors/beacon_ultrasonic.yaml, mount: {xyz: [0, 0, 0.15]}}
controller: {type: extended_integrator_manifold, rate_hz: 100, k1: 1.5, k2: 9.0}
reference: {type: goal, pose: [1.0, -1.5, 0.0]}
