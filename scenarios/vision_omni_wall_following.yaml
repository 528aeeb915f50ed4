# Wall following with an omnidirectional camera, car-like robot (book 9.5.2): in the office hall
# the car starts 1.4 m from the south wall (y = 0), heading 10 deg toward it, and holds
# d_0 = 1.0 m by the steering law (9.58), with the wall's distance and heading read from the floor
# edge in the omnidirectional image (no pose is used).
# Run: wmr-sense run scenarios/vision_omni_wall_following.yaml --camera-frames 10
name: vision_omni_wall_following
description: book 9.5.2 - wall following with an omni camera, car-like robot, office hall
world: office
robot: robots/car.yaml
start_pose: [9.0, 1.4, -10.0]
duration_s: 20
seed: 1
physics_rate_hz: 100
log_rate_hz: 20
feedback: truth
sensors:
  omni:
    spec: sensors/vision_omni_wall.yaml
    mount: {xyz: [0.0, 0.0, 0.5], rpy_deg: [0, 0, 0]}
estimator: {type: truth}
controller: {type: omni_wall_following, camera: omni, rate_hz: 20, v_m_s: 0.4, d0_m: 1.0, side: right,
             K_p: 1.0, K_v: 1.6, k_steer: 8.0}
reference: {type: line, start: [9.0, 1.0], heading_deg: 0.0, speed_m_s: 0.4}
