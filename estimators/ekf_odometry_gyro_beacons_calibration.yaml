# EKF localization from encoder odometry with a gyro driving the heading increment, updated by the
# 4 ceiling beacons; for the calibration room (no slip patch).  For robots whose wheel-difference
# heading is too coarse: with T5c's 2a = 0.06 m one encoder count turns the heading by 1.6 mrad,
# and 2 mm of wheel slip by 33 mrad.
type: ekf
prediction: {source: encoders, sensor: encoders, gyro: gyro}
updates: [beacons]
gate_probability: 0.9999
initial_sigma_xy_m: 0.02
initial_sigma_phi_deg: 1.0
process_noise:
  slip_sigma_m_per_sqrt_m: 0.005
  lateral_sigma_m_per_sqrt_m: 0.002
  gyro_sigma_rad_per_sqrt_s: 0.005
