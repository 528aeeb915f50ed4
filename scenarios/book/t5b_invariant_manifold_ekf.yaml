# T5b (Sec 13.5, 6.117a): kinematic invariant-manifold law C13 from (-1.5, 4, -2.3 rad) to the
# origin, k1 = 4, k2 = 10, dt = 0.01 s; P(t) = P(0) e^{-8t}, s(t) = s(0) e^{-10t}.
# Estimate-fed twin of t5b_invariant_manifold.yaml (--set feedback=truth for the truth-fed run,
# same seed): an EKF from encoder odometry (read at the 100 Hz control rate) and the 4 ceiling
# beacons.  Shifted by (-1.8, -2) from the book (t5b is shifted by (+1, -1.5)): goal
# (-1.8, -2, 0), start (-3.3, 2, -131.78 deg), where 3-4 beacons are in sight all along the path.
# Physics at the book's 100 Hz.  The law starts at v = 60 m/s, omega = 16 rad/s: the encoders
# follow because the simulated wheels turn with the command that moves the robot over each tick
# (they once turned with the previous command's speeds: 0.6 m behind at the start, NEES in band 78 %).
# Measured (seed 1): P and s decay as the book's until P ~ (5 cm)^2, |s| ~ 7e-3 (about 1 s);
# then the robot does not park but keeps moving within 7 cm of the goal: P -> 0 lets the terms
# k2 s x2 / P, k2 s x1 / P of (6.117a) amplify the estimate's ~8 mm error (as T5a; docs/controllers.md).
name: t5b_invariant_manifold_ekf
world: calibration
robot: {model: diff_drive, geometry: {wheel_radius_m: 0.05, half_track_m: 0.15}, footprint: {shape: circle, radius_m: 0.2, height_m: 0.15}}
start_pose: [-3.3, 2.0, -131.78029288008658]
duration_s: 3
seed: 1
physics_rate_hz: 100
feedback: estimate
estimator: estimators/ekf_odometry_beacons_calibration.yaml
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml, rate_hz: 100}
  beacons: {spec: sensors/beacon_ultrasonic.yaml, mount: {xyz: [0, 0, 0.15]}}
controller: {type: invariant_manifold, rate_hz: 100, k1: 4.0, k2: 10.0}
reference: {type: goal, pose: [-1.8, -2.0, 0.0]}
