# Pure pursuit (Example 2.3, 2.57) of the car along a circle, fed by odometry.
name: pure_pursuit
world: calibration
robot: robots/car.yaml
start_pose: [1.4, 0.0, 90.0]
duration_s: 40
seed: 1
physics_rate_hz: 100
feedback: estimate
estimator: {type: odometry, encoders: encoders}
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml, mount: {xyz: [0, 0, 0.05], rpy_deg: [0, 0, 0]}}
controller: {type: pure_pursuit, rate_hz: 20, lookahead_m: 0.8, speed_m_s: 0.4}
reference: {type: circle, center: [0.0, 0.0], radius_m: 1.2, speed_m_s: 0.4}
