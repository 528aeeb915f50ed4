# The follower of book 9.5.3 / 13.7 (N7: l_d = 0.50 m, varphi_d = 0, K_l = 200, K_varphi = 10,
# mu_l = 0.005, mu_varphi = 0.1) behind a MOVING leader: a second Pioneer that drives a straight
# line at 0.15 m/s on its own tracking controller, carrying the four-mark pattern of
# sensors/vision_leader_pattern.yaml on its back (a 0.30 m square of 0.05 m marks about 0.45 m
# high, on a white board).  The follower starts 0.93 m behind the pattern and 0.1 m to the side;
# it must settle at l = 0.5 m behind it facing it, without saturating, while its estimate (9.66)
# of the leader's speed approaches the true 0.15 m/s.
# Run: wmr-sense run scenarios/vision_leader_moving.yaml --camera-frames 10
name: vision_leader_moving
description: book 9.5.3 / 13.7 - leader-follower law behind a moving leader robot (four-mark pattern, N7)
world: vision_lab
robot: robots/pioneer.yaml
start_pose: [-3.2, -2.1, 5.0]
duration_s: 30
seed: 1
physics_rate_hz: 100
log_rate_hz: 20
feedback: truth
body_material: panel
sensors:
  cam:
    spec: sensors/vision_leader_pattern.yaml
    mount: {xyz: [0.0, 0.0, 0.45], rpy_deg: [0, 0, 0]}
estimator: {type: truth}
controller: {type: leader_follower, camera: cam, rate_hz: 20, l_d_m: 0.5, varphi_d_deg: 0.0,
             K_l_mm_s: 200.0, mu_l_per_mm: 0.005, K_varphi_deg_s: 10.0, mu_varphi_per_deg: 0.1}
reference: {type: goal, pose: [1.0, -2.0, 0.0]}     # not used by the law (it reads the images)
robots:
  leader:
    robot: robots/pioneer.yaml
    start_pose: [-2.0, -2.0, 0.0]
    feedback: truth
    controller: {type: lyapunov_tracking, rate_hz: 20, K_x: 1.0, K_phi: 3.0}
    reference: {type: line, start: [-2.0, -2.0], heading_deg: 0.0, speed_m_s: 0.15}
    # in the leader's frame (x forward, z up from the floor): its base, and the pattern on its
    # back facing -x; seen from behind: red lower left, green lower right, yellow upper right,
    # magenta upper left (left = the leader's +y)
    body:
      - {name: base, box: {size: [0.455, 0.381, 0.237]}, pose: {xyz: [0.0, 0.0, 0.1185]}, material: panel}
      - {name: board, box: {size: [0.01, 0.45, 0.50]}, pose: {xyz: [-0.235, 0.0, 0.45]}, material: panel}
      - {name: red, box: {size: [0.004, 0.05, 0.05]}, pose: {xyz: [-0.2415, 0.15, 0.30]}, material: mark_red,
         obstacle: false}
      - {name: green, box: {size: [0.004, 0.05, 0.05]}, pose: {xyz: [-0.2415, -0.15, 0.30]}, material: mark_green,
         obstacle: false}
      - {name: yellow, box: {size: [0.004, 0.05, 0.05]}, pose: {xyz: [-0.2415, -0.15, 0.60]}, material: mark_yellow,
         obstacle: false}
      - {name: magenta, box: {size: [0.004, 0.05, 0.05]}, pose: {xyz: [-0.2415, 0.15, 0.60]}, material: mark_magenta,
         obstacle: false}
