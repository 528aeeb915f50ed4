# EKF localization from encoder odometry and the 4 ceiling beacons, tuned for the calibration room
# (vinyl floor, no slip patch): the process noise follows the encoders' own slip (2 mm per sqrt(m))
# with margin, so the heading is not loosened by the office's slip bursts (ekf_odometry_beacons.yaml).
type: ekf
prediction: {source: encoders, sensor: encoders}
updates: [beacons]
gate_probability: 0.9999
initial_sigma_xy_m: 0.02
initial_sigma_phi_deg: 1.0
process_noise:
  slip_sigma_m_per_sqrt_m: 0.005
  lateral_sigma_m_per_sqrt_m: 0.002
  turn_sigma_rad_per_sqrt_rad: 0.01
  drift_sigma_rad_per_sqrt_m: 0.005
