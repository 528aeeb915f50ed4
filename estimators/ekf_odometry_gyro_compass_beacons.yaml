# EKF localization for the office: encoder odometry with the gyro driving the heading increment,
# updated by the digital compass and the ultrasonic beacon ranges (trilateration geometry).
# Sensor names refer to the scenario's mounts: encoders, gyro, compass, beacons.
# Tuning (measured on scenarios/estimation_office.yaml, see docs/estimators.md): the compass's
# nominal R (0.5 deg noise + 1 deg quantization) ignores its slowly varying errors (hard iron, the
# office's magnetic disturbance zones), which a white-noise filter would average away and become
# overconfident; r_scale 30 (sigma ~3 deg) keeps the NEES inside its 95 % band.
type: ekf
prediction: {source: encoders, sensor: encoders, gyro: gyro}
updates:
  - {sensor: compass, r_scale: 30}
  - beacons
gate_probability: 0.99
initial_sigma_xy_m: 0.05
initial_sigma_phi_deg: 2.0
process_noise:
  slip_sigma_m_per_sqrt_m: 0.01
  lateral_sigma_m_per_sqrt_m: 0.003
  turn_sigma_rad_per_sqrt_rad: 0.02
  drift_sigma_rad_per_sqrt_m: 0.005
  pose_sigma_m_per_sqrt_s: 0.001
  heading_sigma_rad_per_sqrt_s: 0.0005
  gyro_sigma_rad_per_sqrt_s: 0.005
