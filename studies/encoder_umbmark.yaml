# UMBmark-style odometry calibration (Borenstein): a 2 m square (rounded corners, 0.5 m/s) run
# counter-clockwise and clockwise under ground-truth control while dead reckoning integrates the
# wheel encoders.  Unequal wheel diameters e_d = d_R/d_L are in the encoders; a wrong wheelbase
# e_b = b_actual/b_nominal is the odometry's assumption.  The return-position error of the
# dead-reckoned estimate is the UMBmark figure.
name: encoder_umbmark
description: >
  Systematic odometry errors in a UMBmark-style test: a differential-drive robot drives a 2 m
  square both ways under perfect control while dead reckoning from its wheel encoders; how far
  the dead-reckoned pose ends from the true one for unequal wheel diameters (e_d) and a wrong
  wheelbase (e_b).  Encoders without random slip (sensors/encoders_umbmark.yaml).
scenario: ../scenarios/default.yaml
seed: 7
trials_per_point: 1
overrides:
  duration_s: 19
  feedback: truth
  start_pose: [13.0, 2.75, 0.0]
  sensors: {encoders: {spec: sensors/encoders_umbmark.yaml}}
  estimator: {type: odometry, encoders: encoders, wheelbase_ratio: 1.0}
grid:
  sensors.encoders.diameter_ratio: [1.0, 1.005]
  estimator.wheelbase_ratio: [0.995, 1.0, 1.005]
  reference:
    labels: [counter-clockwise, clockwise]
    values:
      - {type: spline, speed_m_s: 0.5, waypoints: [[13.0, 2.75], [14.7, 2.75], [15.0, 3.05], [15.0, 4.45], [14.7, 4.75],
                                                     [13.3, 4.75], [13.0, 4.45], [13.0, 3.05], [13.3, 2.75], [13.6, 2.75]]}
      - {type: spline, speed_m_s: 0.5, waypoints: [[13.0, 2.75], [14.7, 2.75], [15.0, 2.45], [15.0, 1.05], [14.7, 0.75],
                                                     [13.3, 0.75], [13.0, 1.05], [13.0, 2.45], [13.3, 2.75], [13.6, 2.75]]}
metrics: [position_error_final_m, position_rmse_m, heading_rmse_rad, tracking_rms_m]
