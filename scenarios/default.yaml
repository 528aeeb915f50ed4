# The default scenario (what `make demo` runs): a Pioneer-like differential-drive robot in the
# office hall tracks a figure-eight with the book's Lyapunov controller (C1, 5.57) fed by the
# EKF's estimate: encoder odometry with the gyro for prediction, compass and ultrasonic-beacon
# updates (estimators/ekf_odometry_gyro_compass_beacons.yaml).  The sonar ring and the laser are
# simulated too (for the range-based estimators: swap the estimator line for
# estimators/pf_laser_map.yaml).  Compare with truth-fed control: `wmr-sense compare` on this file.
name: default
description: EKF-fed Lyapunov tracking of a figure-eight in the office hall (encoders, gyro, compass, beacons, sonar ring, laser)
world: office
robot: robots/pioneer.yaml
start_pose: [14.0, 3.75, 26.57]     # on the figure-eight at t = 0, heading along its tangent
duration_s: 60
seed: 1
physics_rate_hz: 100
log_rate_hz: 20
feedback: estimate
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml}
  gyro: {spec: sensors/gyro_mems.yaml, mount: {xyz: [0, 0, 0.2]}}
  compass: {spec: sensors/compass_digital.yaml, mount: {xyz: [0.1, 0, 0.25]}}
  beacons: {spec: sensors/beacon_ultrasonic.yaml, mount: {xyz: [0, 0, 0.3]}}
  sonar_ring: {spec: sensors/sonar_ring24.yaml, mount: {xyz: [0, 0, 0.1]}}
  laser: {spec: sensors/laser_sick_lms200.yaml, mount: {xyz: [0.15, 0, 0.35]}}
estimator: estimators/ekf_odometry_gyro_compass_beacons.yaml
controller: {type: lyapunov_tracking, rate_hz: 20, K_x: 1.0, K_phi: 3.0}
reference: {type: figure_eight, center: [14.0, 3.75], half_length_m: 3.0, half_width_m: 1.5, period_s: 60}
