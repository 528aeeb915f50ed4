# Scan localization in clutter: a TurtleBot3-like differential drive circles the free ring of the
# clutter arena (40 obstacles: pillars, boxes, hexagons, thin poles, a glass pane) on the EKF's
# estimate (encoder odometry + the 360-beam lidar against the mesh, each beam gated on its own).
# The lidar's head here takes all beams at once; scenarios/estimation_clutter_rotating.yaml turns
# it once per scan (scan_period_s: 0.2), which the filter follows beam by beam.
name: estimation_clutter
description: EKF in the loop in a cluttered arena - encoders and a 360-beam lidar against the mesh
world: clutter_arena
robot:
  model: diff_drive
  geometry: {wheel_radius_m: 0.033, half_track_m: 0.08}
  footprint: {shape: circle, radius_m: 0.105, height_m: 0.19, offset_x_m: -0.03}
  limits: {wheel_speed_rad_s: 6.7, wheel_accel_rad_s2: 20}
start_pose: [1.6, 0.0, 90.0]
duration_s: 60
seed: 1
physics_rate_hz: 100
log_rate_hz: 20
feedback: estimate
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml, overrides: {lines_per_rev: 1024}}
  lidar: {spec: sensors/lidar_lds01.yaml, mount: {xyz: [-0.03, 0, 0.17]}}
estimator: estimators/ekf_odometry_lidar.yaml
controller: {type: lyapunov_tracking, rate_hz: 20, K_x: 1.0, K_phi: 3.0}
reference: {type: circle, center: [0.0, 0.0], radius_m: 1.6, speed_m_s: 0.15, phase_deg: 0.0}
