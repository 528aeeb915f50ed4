# Omnidirectional visual servoing (book 9.9.3 / Example 9.4, the experiment of 13.7.3): a
# synchro-drive-like base with the hyperbolic camera on a 0.45 m mast starts 1 m from a square
# target (four coloured marks, side 0.12 m) seen 37 deg off its axis; a virtual perspective view of
# the omnidirectional image is kept on the target, and the image-based law (9.34; the PD form of
# 13.7.3 with Kd = 0: a derivative of 33 ms frame differences would amplify the pixel noise) drives
# its four corners to a centred square of half side eta = 15 px (the square 0.72 m straight ahead).
# Timing as in book N10: a 33 ms visual loop, a 7.5 ms execution loop; pixel noise 2 px^2 (N12).
# Run: wmr-sense run scenarios/vision_omni_servo.yaml --camera-frames 30
name: vision_omni_servo
description: book 9.9.3 - omni IBVS on a virtual perspective view, four-corner features
world: vision_lab
robot: robots/vision_synchro.yaml
start_pose: [-3.6, 3.2, 0.0]
duration_s: 15
seed: 1
physics_rate_hz: 2000
log_rate_hz: 20
feedback: truth
sensors:
  omni:
    spec: sensors/vision_omni_square.yaml
    mount: {xyz: [0.0, 0.0, 0.45], rpy_deg: [0, 0, 0]}
estimator: {type: truth}
controller: {type: omni_visual_servo, camera: omni, rate_hz: 133.33333333333334, eta_px: 15.0,
             Kp: 0.8, Kd: 0.0, z_m: 1.0, max_speed_m_s: 0.3}
reference: {type: goal, pose: [-3.0, 3.28, 0.0]}
