# C5 (Sec 5.6.1): two-step parking of the rear-drive car at the room centre, fed by odometry.
name: c5_car_parking
world: calibration
robot: robots/car.yaml
start_pose: [2.0, 0.4, 10.0]
duration_s: 25
seed: 1
physics_rate_hz: 100
feedback: estimate
estimator: {type: odometry, encoders: encoders}
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml, mount: {xyz: [0, 0, 0.05], rpy_deg: [0, 0, 0]}}
controller: {type: car_parking, rate_hz: 50, speed_m_s: 0.3, q1: 10.0, K1: 2.0, K2: 6.0}
reference: {type: goal, pose: [0.0, 0.0, 0.0]}
