# EKF localization from encoder odometry and ultrasonic beacon ranges only (book Sec 12.6.2
# trilateration as a filter update; beacons out of sight are NaN and dropped row by row).
type: ekf
prediction: {source: encoders, sensor: encoders}
updates: [beacons]
gate_probability: 0.99
initial_sigma_xy_m: 0.05
initial_sigma_phi_deg: 2.0
process_noise:
  slip_sigma_m_per_sqrt_m: 0.01
  turn_sigma_rad_per_sqrt_rad: 0.02
  drift_sigma_rad_per_sqrt_m: 0.005
