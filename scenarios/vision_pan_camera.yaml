# Pose stabilization with a pan camera that keeps the target in view (book Sec 9.5.1 on the robot
# of Example 9.1, Fig. 9.4), with N9's numbers: the target S stands d = 2.95 m along x, the
# features' focal length l_f = 1, the pan axis L1 = 0.51 m ahead of Q and the camera's centre
# L2 = 0.11 m along the camera axis.  The pose x = (x, y, phi, psi) is estimated from the three
# bearing features f = y / x of the posts D, E, F (9.53, iterated) and psi, and driven to x_d = 0
# by the chained-form invariant-manifold law (6.81a) while the pan rate (9.50a) keeps the camera
# on S.  The camera sees +-30 deg and renders at 20 Hz with 2 px^2 pixel noise.
# `feedback: truth` only supplies psi (the pan encoder); the pose comes from the image.
# Run: wmr-sense run scenarios/vision_pan_camera.yaml --camera-frames 20
name: vision_pan_camera
description: book 9.5.1 / Ex. 9.1 - pose stabilization keeping three points in a pan camera's view (N9)
world: vision_pan
robot: robots/pioneer_pan.yaml
start_pose: [-1.0, 0.6, -20.0]
duration_s: 30
seed: 1
physics_rate_hz: 100
log_rate_hz: 20
feedback: truth
sensors:
  cam:
    spec: sensors/vision_pan_camera.yaml
    mount: {xyz: [0.51, 0.0, 0.4], rpy_deg: [0, 0, 0]}
estimator: {type: truth}
controller: {type: pan_camera_stabilization, camera: cam, rate_hz: 20, target_distance_m: 2.95,
             marks: [[0.0, -0.5], [-0.5, 0.0], [0.0, 0.5]], L1_m: 0.51, L2_m: 0.11, l_f: 1.0,
             k1: 0.5, k2: 1.5, k4: 3.0}
reference: {type: goal, pose: [0.0, 0.0, 0.0]}
