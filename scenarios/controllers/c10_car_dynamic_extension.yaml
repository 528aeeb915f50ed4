# C10 (Example 6.7): car flatness / dynamic extension tracking a spline, fed by odometry.
name: c10_car_dynamic_extension
world: calibration
robot: robots/car.yaml
start_pose: [-3.0, -1.0, 0.0]
duration_s: 16
seed: 1
physics_rate_hz: 100
feedback: estimate
estimator: {type: odometry, encoders: encoders}
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml, mount: {xyz: [0, 0, 0.05], rpy_deg: [0, 0, 0]}}
controller: {type: car_dynamic_extension, rate_hz: 50, K0: 8.0, K1: 12.0, K2: 6.0}
reference: {type: spline, waypoints: [[-3.0, -1.0], [-1.0, 0.0], [1.0, -0.5], [3.0, 0.5]], speed_m_s: 0.5, ramp_s: 2.0}
