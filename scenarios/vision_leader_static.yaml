# The follower of book 9.5.3 / 13.7 (N7: l_d = 0.50 m, varphi_d = 0, K_l = 200, K_varphi = 10,
# mu_l = 0.005, mu_varphi = 0.1) behind a leader that stands still: the leader board of
# vision_lab plays the leader's pattern.  The follower starts 1.43 m away, 12 deg off the
# pattern's bearing, and must settle at l = 0.5 m facing it, without saturating; the leader's
# speed estimate (9.66) must stay near 0.  (A moving leader needs moving bodies in the world.)
# The leader's pattern is vision_lab's leader board (a 0.30 m square of marks at (-3, -4), facing +y).
# Run: wmr-sense run scenarios/vision_leader_static.yaml --camera-frames 10
name: vision_leader_static
description: book 9.5.3 - leader-follower law behind a standing leader (four-mark pattern, N7)
world: vision_lab
robot: robots/pioneer.yaml
start_pose: [-2.7, -2.6, -90.0]
duration_s: 15
seed: 1
physics_rate_hz: 100
log_rate_hz: 20
feedback: truth
sensors:
  cam:
    spec: sensors/vision_leader_pattern.yaml
    mount: {xyz: [0.0, 0.0, 0.45], rpy_deg: [0, 0, 0]}
estimator: {type: truth}
controller: {type: leader_follower, camera: cam, rate_hz: 20, l_d_m: 0.5, varphi_d_deg: 0.0,
             K_l_mm_s: 200.0, mu_l_per_mm: 0.005, K_varphi_deg_s: 10.0, mu_varphi_per_deg: 0.1}
reference: {type: goal, pose: [-3.0, -3.5, -90.0]}
