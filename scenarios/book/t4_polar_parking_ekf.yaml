# T4 (Sec 13.4, Example 5.4): polar (Aicardi) parking C4 from (-1, 1, 3 pi/4) to (0, 0, 0) with
# K1 = 3, K2 = 6, q2 = 1; initial polar error (sqrt 2, -pi, -pi/4).  Unshifted (the room centre is free).
# Fed by an EKF: encoder odometry + ultrasonic ranges to the 4 ceiling beacons (--set feedback=truth to compare).
name: t4_polar_parking_ekf
world: calibration
# Unlimited wheels (the book's kinematic example): the law starts with omega = K2 zeta = -6 pi rad/s.
robot: {model: diff_drive, geometry: {wheel_radius_m: 0.05, half_track_m: 0.15}, footprint: {shape: circle, radius_m: 0.2, height_m: 0.15}}
start_pose: [-1.0, 1.0, 135.0]
duration_s: 8
seed: 1
physics_rate_hz: 200
feedback: estimate
estimator: estimators/ekf_odometry_beacons.yaml
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml, mount: {xyz: [0, 0, 0.05], rpy_deg: [0, 0, 0]}}
  beacons: {spec: sensors/beacon_ultrasonic.yaml, mount: {xyz: [0, 0, 0.15]}}
controller: {type: polar_parking, rate_hz: 100, K1: 3.0, K2: 6.0, q2: 1.0}
reference: {type: goal, pose: [0.0, 0.0, 0.0]}
