# EKF localization for the office: encoder odometry with the gyro driving the heading increment,
# updated by the digital compass and the ultrasonic beacon ranges (trilateration geometry).
# Sensor names refer to the scenario's mounts: encoders, gyro, compass, beacons.
# Tuning (Monte-Carlo over 30 seeds of scenarios/default.yaml, see docs/estimators.md): the
# compass's model predicts its calibrated hard iron, so its R is its own noise (0.5 deg white +
# 1 deg quantization); slip bursts on the wet floor show as a disagreement between the encoders'
# and the gyro's heading increments, and such increments get the slip's distance variance.
# The along-track slip noise assumed is the encoders' own (sensors/encoders_pioneer.yaml:
# 0.002 m per sqrt(m)); 1.5 times that made the filter pessimistic on straights.  The gyro's
# scale-factor error (its spec: 1 %) is assumed as a heading random walk of 0.01 rad per sqrt(rad) turned.
type: ekf
prediction: {source: encoders, sensor: encoders, gyro: gyro}
updates:
  - compass
  - beacons
gate_probability: 0.99
initial_sigma_xy_m: 0.05
initial_sigma_phi_deg: 2.0
process_noise:
  slip_sigma_m_per_sqrt_m: 0.002
  lateral_sigma_m_per_sqrt_m: 0.0005
  turn_sigma_rad_per_sqrt_rad: 0.02
  drift_sigma_rad_per_sqrt_m: 0.005
  pose_sigma_m_per_sqrt_s: 0.0005
  heading_sigma_rad_per_sqrt_s: 0.0005
  gyro_sigma_rad_per_sqrt_s: 0.005
  gyro_scale_sigma_rad_per_sqrt_rad: 0.01
  slip_detection_sigma: 3.0
