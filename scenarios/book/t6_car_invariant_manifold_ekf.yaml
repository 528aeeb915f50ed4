# T6 (Sec 6.4.3): the car chained-form invariant-manifold law C16 (6.101, corrected s4) with
# k1 = 2, k2 = 0, k3 = 4 and the poles (-2, -3), i.e. g = (-30, -84).  The book's example is pure
# algebra; this run parks the rear-drive car from (-2, 0.2, 0) relative to the goal.
# Estimate-fed twin of t6_car_invariant_manifold.yaml (--set feedback=truth for the truth-fed run,
# same seed): an EKF from the rear-wheel encoders (car_rear odometry (12.19a) with the heading
# from the steering angle (12.20); the encoders also report the steering angle, which the law
# reads through the chain's x2 = tan psi / (D cos^3 phi)), read at the 200 Hz control rate, and
# the 4 ceiling beacons.  Shifted by (+1, -2): start (-1, -1.8, 0), goal (1, -2, 0), where all four
# beacons are in sight.
name: t6_car_invariant_manifold_ekf
world: calibration
robot: robots/car.yaml
start_pose: [-1.0, -1.8, 0.0]
duration_s: 8
seed: 1
physics_rate_hz: 200
feedback: estimate
estimator: estimators/ekf_odometry_beacons_calibration.yaml
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml, rate_hz: 200}
  beacons: {spec: sensors/beacon_ultrasonic.yaml, mount: {xyz: [0, 0, 0.15]}}
controller: {type: car_invariant_manifold, rate_hz: 200, k1: 2.0, k2: 0.0, k3: 4.0, poles: [-2.0, -3.0]}
reference: {type: goal, pose: [1.0, -2.0, 0.0]}
