# EKF localization outdoors (campus): encoders + gyro prediction, compass and standalone GPS
# updates.  The GPS R is the receiver's own fix covariance (HDOP-scaled); the 0.99 NIS gate drops
# jumps.  Measured on scenarios/estimation_campus.yaml (60 s): NEES share in band 0.85 with the
# GPS at its own R; widening it (r_scale 4) lowers the RMSE from 0.47 m to 0.15 m
# (the correlated GPS error pulls less) but makes the filter over-conservative (share 0.78).
type: ekf
prediction: {source: encoders, sensor: encoders, gyro: gyro}
updates:
  - {sensor: compass, r_scale: 30}
  - gps
gate_probability: 0.99
initial_sigma_xy_m: 0.5
initial_sigma_phi_deg: 5.0
process_noise:
  slip_sigma_m_per_sqrt_m: 0.01
  turn_sigma_rad_per_sqrt_rad: 0.02
  drift_sigma_rad_per_sqrt_m: 0.005
  gyro_sigma_rad_per_sqrt_s: 0.005
