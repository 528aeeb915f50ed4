# The outdoor sensors on a Pioneer-like robot on the campus' open ground: standalone and
# differential GPS (the buildings shadow satellites), compasses (the steel hall's disturbance is
# at (23, 3)), a rotating optical bearing head seeing the four building beacons, gyro, encoders.
name: outdoor_campus
description: GPS, compass, optical beacons, gyro and encoders on the campus
world: campus
robot: robots/pioneer.yaml
start_pose: [3.0, 0.0, 90.0]
duration_s: 60
seed: 5
physics_rate_hz: 100
log_rate_hz: 10
feedback: truth
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml}
  gyro: {spec: sensors/gyro_mems.yaml, mount: {xyz: [0, 0, 0.2]}}
  compass: {spec: sensors/compass_digital.yaml, mount: {xyz: [0.1, 0, 0.25]}}
  compass_analog: {spec: sensors/compass_analog8.yaml, mount: {xyz: [0.1, 0.05, 0.25]}}
  gps: {spec: sensors/gps_standalone.yaml, mount: {xyz: [-0.1, 0, 0.4]}}
  dgps: {spec: sensors/gps_differential.yaml, mount: {xyz: [-0.1, 0.05, 0.4]}}
  bearings: {spec: sensors/beacon_optical.yaml, mount: {xyz: [0, 0, 0.45]}}
estimator: {type: odometry, encoders: encoders}
controller: {type: lyapunov_tracking, rate_hz: 20, K_x: 1.0, K_phi: 3.0}
reference: {type: circle, center: [0.0, 0.0], radius_m: 3.0, speed_m_s: 0.3}
