# C11 (Example 6.8): car linearization at a point ahead of the front wheel, a circle, fed by odometry.
name: c11_car_point_linearization
world: calibration
robot: robots/car.yaml
start_pose: [0.9, -0.6, 90.0]
duration_s: 30
seed: 1
physics_rate_hz: 100
feedback: estimate
estimator: {type: odometry, encoders: encoders}
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml, mount: {xyz: [0, 0, 0.05], rpy_deg: [0, 0, 0]}}
controller: {type: car_point_linearization, rate_hz: 50, L_m: 0.3, k_p1: 1.0, k_p2: 1.0}
reference: {type: circle, center: [0.0, 0.0], radius_m: 1.2, speed_m_s: 0.4}
