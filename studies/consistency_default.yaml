# Is the default estimator consistent?  Not from one seed: 30 seeded runs of the default scenario
# (EKF on encoders + gyro, compass and ultrasonic beacons, estimate-fed Lyapunov tracking on the
# figure-eight), 20 s each.  The report's Monte-Carlo section averages the NEES over the 30 runs at
# every logged time and tests it against the 30-run 95 % band of chi-square(90)/30, [2.19, 3.94].
name: consistency_default
description: >
  Monte-Carlo consistency of the default EKF (scenarios/default.yaml): 30 seeds x 20 s.  The
  average NEES over the runs at each time against the 30-run chi-square band, the share of time
  inside it and the verdict, and each sensor's average NIS.
scenario: ../scenarios/default.yaml
seed: 30
trials_per_point: 30
overrides:
  duration_s: 20
metrics: [position_rmse_m, heading_rmse_rad, nees_mean, nees_share_in_band, gate_rejections]
