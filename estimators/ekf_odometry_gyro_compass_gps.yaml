# EKF localization outdoors (campus): encoders + gyro prediction, compass and standalone GPS
# updates.  The GPS error is Gauss-Markov correlated (not white): r_scale 4 widens its R so the
# filter does not average the correlated error away.  The 0.99 NIS gate drops multipath jumps.
type: ekf
prediction: {source: encoders, sensor: encoders, gyro: gyro}
updates:
  - {sensor: compass, r_scale: 30}
  - {sensor: gps, r_scale: 4}
gate_probability: 0.99
initial_sigma_xy_m: 0.5
initial_sigma_phi_deg: 5.0
process_noise:
  slip_sigma_m_per_sqrt_m: 0.01
  turn_sigma_rad_per_sqrt_rad: 0.02
  drift_sigma_rad_per_sqrt_m: 0.005
  gyro_sigma_rad_per_sqrt_s: 0.005
