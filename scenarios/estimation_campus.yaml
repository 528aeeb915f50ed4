# Estimator-in-the-loop outdoors: the Pioneer circles among the campus poles.  Default estimator:
# EKF with encoders + gyro prediction, compass and standalone GPS updates.  Swap in
#   estimators/ukf_odometry_landmarks.yaml (laser poles) or estimators/ekf_slam_landmarks.yaml.
name: estimation_campus
description: EKF in the loop outdoors - encoders, gyro, compass, GPS; laser poles mounted
world: campus
robot: robots/pioneer.yaml
start_pose: [3.0, 0.0, 90.0]
duration_s: 60
seed: 2
physics_rate_hz: 100
log_rate_hz: 20
feedback: estimate
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml}
  gyro: {spec: sensors/gyro_mems.yaml, mount: {xyz: [0, 0, 0.2]}}
  compass: {spec: sensors/compass_digital.yaml, mount: {xyz: [0.1, 0, 0.25]}}
  gps: {spec: sensors/gps_standalone.yaml, mount: {xyz: [-0.1, 0, 0.4]}}
  laser_poles: {spec: sensors/laser_sick_lms200.yaml, mount: {xyz: [0.15, 0, 0.35]},
                overrides: {type: laser_landmarks, fov_deg: 360, resolution_deg: 0.25, rate_hz: 5}}
estimator: estimators/ekf_odometry_gyro_compass_gps.yaml
controller: {type: lyapunov_tracking, rate_hz: 20, K_x: 1.0, K_phi: 3.0}
reference: {type: circle, center: [0.0, 0.0], radius_m: 3.0, speed_m_s: 0.3}
