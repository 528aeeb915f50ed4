# Omnidirectional line following with a car-like robot (book 13.7.3), hyperbolic mirror: the camera's
# viewpoint sits 0.5 m above the rear-axle midpoint; the image of the painted floor line is a conic
# whose normalised coefficients (h3, h4) give the lateral position y_c = h / sqrt(h3^2 + h4^2) and
# the heading; the chained-form steering law brings y_c to y_c,d = 0.5 m (the robot starts on the
# line, 20 deg off it).
# Run: wmr-sense run scenarios/vision_omni_line_hyperbolic.yaml --camera-frames 10
name: vision_omni_line_hyperbolic
description: book 13.7.3 - omnidirectional line following, car-like robot, hyperbolic mirror
world: vision_lab
robot: robots/car.yaml
start_pose: [-5.0, 0.0, 20.0]
duration_s: 20
seed: 1
physics_rate_hz: 100
log_rate_hz: 20
feedback: truth
sensors:
  omni:
    spec: sensors/vision_omni_line_hyperbolic.yaml
    mount: {xyz: [0.0, 0.0, 0.5], rpy_deg: [0, 0, 0]}
estimator: {type: truth}
controller: {type: omni_line_following, camera: omni, rate_hz: 20, v_m_s: 0.4, y_cd_m: 0.5, K_p: 1.0,
             K_d: 1.6, k_steer: 8.0}
reference: {type: line, start: [-5.0, 0.5], heading_deg: 0.0, speed_m_s: 0.4}
