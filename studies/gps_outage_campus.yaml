# GPS outage on the campus: an EKF fuses wheel-encoder odometry with differential GPS (~1 m);
# the GPS gives nothing from t = 15 s for the outage length.  Good encoders (1 cm slip per
# sqrt(m)) against poor ones (10 cm per sqrt(m)): how far does the estimate drift without fixes?
name: gps_outage_campus
description: >
  Localization error against GPS outage length: a differential-drive robot circles on the
  campus (ground-truth control) while an EKF fuses wheel-encoder odometry with differential GPS
  (about 1 m error, correlated over a minute).  The GPS is off from t = 15 s for 0, 10, 20 or
  30 s of the 45 s run, with good or poor (slipping) encoders; the peak and final position
  errors of the estimate show how fast dead reckoning drifts without fixes.
scenario: ../scenarios/outdoor_campus.yaml
seed: 99
trials_per_point: 2
overrides:
  duration_s: 45
  sensors:
    encoders: {spec: sensors/encoders_pioneer.yaml}
    gps: {spec: sensors/gps_differential.yaml, mount: {xyz: [-0.1, 0, 0.4]}}
  estimator:
    type: ekf
    prediction: {source: encoders, sensor: encoders}
    updates: [gps]
    process_noise: {slip_sigma_m_per_sqrt_m: 0.1, drift_sigma_rad_per_sqrt_m: 0.02}
grid:
  sensors.gps.failures:
    labels: ["0 s", "10 s", "20 s", "30 s"]
    values:
      - []
      - [{start_s: 15, end_s: 25}]
      - [{start_s: 15, end_s: 35}]
      - [{start_s: 15, end_s: 45}]
  sensors.encoders.slip_sigma_m_per_sqrt_m: [0.01, 0.1]
metrics: [position_error_max_m, position_error_final_m, position_rmse_m, heading_rmse_rad, sensors.gps.updates]
