# UKF localization from encoder odometry and laser pole landmarks (range-bearing, 12.64 with the
# mount offset; known correspondence from the laser_landmarks extractor; each row gated alone).
type: ukf
prediction: {source: encoders, sensor: encoders, gyro: gyro}
updates: [laser_poles]
gate_probability: 0.99
alpha: 1.0
beta: 2.0
kappa: 0.0
initial_sigma_xy_m: 0.05
initial_sigma_phi_deg: 2.0
process_noise:
  slip_sigma_m_per_sqrt_m: 0.01
  turn_sigma_rad_per_sqrt_rad: 0.02
  drift_sigma_rad_per_sqrt_m: 0.005
  gyro_sigma_rad_per_sqrt_s: 0.005
