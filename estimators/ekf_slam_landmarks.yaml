# EKF-SLAM (12.32-12.39) with laser pole landmarks: each landmark enters the state at its first
# sighting (range-bearing initialisation); two wall landmarks are known map points, the global
# reference of (12.66) that makes the absolute map observable (12.47).
type: ekf_slam
prediction: {source: encoders, sensor: encoders, gyro: gyro}
landmark_sensor: laser_poles
anchors: [0, 2]
gate_probability: 0.999
initial_sigma_xy_m: 0.05
initial_sigma_phi_deg: 2.0
process_noise:
  slip_sigma_m_per_sqrt_m: 0.01
  turn_sigma_rad_per_sqrt_rad: 0.02
  drift_sigma_rad_per_sqrt_m: 0.005
  gyro_sigma_rad_per_sqrt_s: 0.005
