# EKF localization from encoder odometry and ultrasonic beacon ranges only (book Sec 12.6.2
# trilateration as a filter update; beacons out of sight are NaN and dropped row by row).
# Without a gyro or compass the heading is only seen through the beacon geometry, so a wheel-slip
# burst (the office's wet floor patch) must fit inside the process noise and the gate: with the
# EKF setup's tighter noise and a 0.99 gate the filter locked itself out after the burst at 14 s
# (78 of 151 readings rejected, NEES above bound - a divergence event); with the values below it
# stays consistent (30 s measured: 1.4 cm RMSE, 3.2 deg heading RMSE, NEES share in band 0.86).
type: ekf
prediction: {source: encoders, sensor: encoders}
updates: [beacons]
gate_probability: 0.9999
initial_sigma_xy_m: 0.05
initial_sigma_phi_deg: 2.0
process_noise:
  slip_sigma_m_per_sqrt_m: 0.02
  turn_sigma_rad_per_sqrt_rad: 0.05
  drift_sigma_rad_per_sqrt_m: 0.03
