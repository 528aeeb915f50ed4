# Straight-line following with a downward-looking camera (book 9.7): a Pioneer-like robot starts
# 0.18 m to the left of a painted line, heading 15 deg away from it, and follows it at 0.3 m/s
# from the line's image features (rho, theta) alone (no pose is used).
# Run: wmr-sense run scenarios/vision_line_following.yaml --camera-frames 10
name: vision_line_following
description: book 9.7 - line following with a downward camera, kinematic law 9.86/9.88
world: vision_lab
robot: robots/pioneer.yaml
start_pose: [-5.0, 0.18, 15.0]
duration_s: 20
seed: 1
physics_rate_hz: 100
log_rate_hz: 20
feedback: truth
sensors:
  down:
    spec: sensors/vision_downward_line.yaml
    mount: {xyz: [0.0, 0.0, 0.4], rpy_deg: [0, 90, 0]}
estimator: {type: truth}
controller: {type: vision_line_following, camera: down, rate_hz: 20, v_m_s: 0.3, k_psi: 2.0,
             theta_a_deg: 45, K_theta: 2.0, mu: 2.506}
reference: {type: line, start: [-5.0, 0.0], heading_deg: 0.0, speed_m_s: 0.3}
