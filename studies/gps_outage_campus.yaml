# GPS outage on the campus: an EKF fuses wheel-encoder odometry with differential GPS; the GPS
# gives nothing between t = 5 s and 5 s + the outage length.  How far does the estimate drift?
name: gps_outage_campus
description: >
  Localization error growth during a GPS outage: a differential-drive robot circles on the
  campus (ground-truth control) while an EKF fuses wheel-encoder odometry with differential GPS.
  The GPS is off from t = 5 s for 0, 10, 20 or 35 s of the 45 s run; the peak and final
  position errors of the estimate show how fast dead reckoning drifts without fixes.
scenario: ../scenarios/outdoor_campus.yaml
seed: 99
trials_per_point: 3
overrides:
  duration_s: 45
  sensors:
    encoders: {spec: sensors/encoders_pioneer.yaml}
    gps: {spec: sensors/gps_differential.yaml, mount: {xyz: [-0.1, 0, 0.4]}}
  estimator: {type: ekf, prediction: {source: encoders, sensor: encoders}, updates: [gps]}
grid:
  sensors.gps.failures:
    labels: ["0 s", "10 s", "20 s", "35 s"]
    values:
      - []
      - [{start_s: 5, end_s: 15}]
      - [{start_s: 5, end_s: 25}]
      - [{start_s: 5, end_s: 40}]
metrics: [position_error_max_m, position_error_final_m, position_rmse_m, heading_rmse_rad, sensors.gps.updates]
