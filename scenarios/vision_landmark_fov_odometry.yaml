# Keeping a landmark in the field of view (book 9.6, Gans and Hutchinson), with the book's
# experiment (N6): start (rho, theta, phi) = (2.75 m, pi/3, 5 pi/6) about the landmark, goal
# "x_d = [-1.2, 0, 0]" read as the Cartesian pose (x, y, phi) = (-1.2 m, 0, 0) in the landmark's
# frame (rho_d = 1.2 m, theta_d = pi, phi_d = 0: the robot faces the landmark; the printed rho_d =
# -1.2 cannot be a distance).  The camera sees +-30 deg (N5).  The switching law alternates the two
# T-curves inside the annulus 1 m < rho < 3 m, then drives along theta = theta_d.
# The landmark (an orange sphere) stands at (2.5, 2.5) in vision_lab; the landmark frame is the
# world frame moved there.  Here rho, theta and phi come from wheel odometry (dead reckoning);
# the bearing psi still comes from the image.
# Run: wmr-sense run scenarios/vision_landmark_fov_odometry.yaml
name: vision_landmark_fov_odometry
description: book 9.6 - landmark in view, pose from wheel odometry
world: vision_lab
robot: robots/pioneer.yaml
start_pose: [3.875, 4.8816, 150.0]
duration_s: 60
seed: 1
physics_rate_hz: 100
log_rate_hz: 20
feedback: estimate
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml, mount: {xyz: [0, 0, 0.05], rpy_deg: [0, 0, 0]}}
  cam:
    spec: sensors/vision_landmark_fov.yaml
    mount: {xyz: [0.0, 0.0, 0.3], rpy_deg: [0, 0, 0]}
estimator: {type: odometry, encoders: encoders}
controller: {type: landmark_fov_switching, camera: cam, rate_hz: 20, landmark_xy: [2.5, 2.5],
             fov_half_deg: 30, rho_min_m: 1.0, rho_max_m: 3.0, rho_d_m: 1.2, theta_d_deg: 180,
             phi_d_deg: 0, speed_m_s: 0.25}
reference: {type: goal, pose: [1.3, 2.5, 0.0]}
