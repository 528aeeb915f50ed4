# EKF localization against the mesh map with a full 360-beam lidar scan: encoder odometry
# prediction, the scan as one update of per-beam ranges (h(x) ray-cast on the world, H analytic).
# In clutter a few beams always fall on the wrong side of an edge the estimate has slightly wrong,
# so each beam is gated on its own (gate: rows, chi-square 1 dof), and the beams beside a jump of
# more than 0.1 m in the predicted scan are not used (edge_jump_m); at most 90 beams per update
# (every k-th valid beam, max_beams), each evaluated at the pose it was taken from when the lidar
# head rotates (scan_period_s > 0), by interpolating the odometry within the scan (that beam's R
# grows by the odometry noise between its time and the filter's).  drift_sigma matches the
# encoders' slip on a 0.16 m track: sqrt(2) 0.002 m/sqrt(m) / 0.16 m = 0.018 rad/sqrt(m).
type: ekf
prediction: {source: encoders, sensor: encoders}
updates:
  - {sensor: lidar, gate: rows, max_beams: 90, edge_jump_m: 0.1}
gate_probability: 0.99
initial_sigma_xy_m: 0.05
initial_sigma_phi_deg: 2.0
process_noise:
  slip_sigma_m_per_sqrt_m: 0.01
  lateral_sigma_m_per_sqrt_m: 0.005
  turn_sigma_rad_per_sqrt_rad: 0.03
  drift_sigma_rad_per_sqrt_m: 0.02
