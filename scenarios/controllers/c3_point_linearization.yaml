# C3 (Sec 5.5): point-ahead linearization of a diff drive tracking a figure-eight, fed by wheel odometry.
name: c3_point_linearization
world: calibration
robot: robots/diff_drive.yaml
start_pose: [0.2, 0.0, 38.66]
duration_s: 40
seed: 1
physics_rate_hz: 100
feedback: estimate
estimator: {type: odometry, encoders: encoders}
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml, mount: {xyz: [0, 0, 0.05], rpy_deg: [0, 0, 0]}}
controller: {type: point_linearization, rate_hz: 20, c_m: 0.2, K_x: 1.0, K_y: 1.0}
reference: {type: figure_eight, center: [0.0, 0.0], half_length_m: 2.0, half_width_m: 0.8, period_s: 40}
