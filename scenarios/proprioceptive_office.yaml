# Every proprioceptive and beacon sensor on a Pioneer-like robot in the office hall,
# driven by the Lyapunov tracker on the true pose while the odometry estimator dead-reckons from
# the wheel encoders (compare its drift with the truth in the run outputs).  GPS is mounted to
# show that it has no fix indoors.
name: proprioceptive_office
description: encoders, gyros, compasses, ultrasonic beacons and (fix-less) GPS in the office hall
world: office
robot: robots/pioneer.yaml
start_pose: [14.0, 3.75, 26.57]
duration_s: 60
seed: 3
physics_rate_hz: 100
log_rate_hz: 20
feedback: truth
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml}
  gyro_mems: {spec: sensors/gyro_mems.yaml, mount: {xyz: [0, 0, 0.2]}}
  gyro_fog: {spec: sensors/gyro_fog.yaml, mount: {xyz: [-0.05, 0, 0.2]}}
  compass_analog: {spec: sensors/compass_analog8.yaml, mount: {xyz: [0.1, 0, 0.25]}}
  compass_digital: {spec: sensors/compass_digital.yaml, mount: {xyz: [0.1, 0.05, 0.25]}}
  ultrasonic_beacons: {spec: sensors/beacon_ultrasonic.yaml, mount: {xyz: [0, 0, 0.3]}}
  gps: {spec: sensors/gps_standalone.yaml, mount: {xyz: [-0.1, 0, 0.3]}}
estimator: {type: odometry, encoders: encoders}
controller: {type: lyapunov_tracking, rate_hz: 20, K_x: 1.0, K_phi: 3.0}
reference: {type: figure_eight, center: [14.0, 3.75], half_length_m: 3.0, half_width_m: 1.5, period_s: 60}
