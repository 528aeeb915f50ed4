# Sonar range noise against EKF and particle-filter localization error in the office: a 24-sonar
# ring corrects wheel-encoder odometry through the map (the EKF linearizes ray-cast expected
# ranges; the PF weighs particles with a likelihood field); the range noise is a fraction of the
# range.  Ground-truth control on the figure-eight.
name: sonar_noise_office
description: >
  Sonar noise against localization error for two estimators: an EKF and a particle filter
  (500 particles) correct wheel-encoder odometry with a 24-transducer sonar ring matched against
  the office map, for sonar range noise of 0.5 %, 2 % and 5 % of the range (20 s on the
  figure-eight, ground-truth control).  Rejected updates are sonar readings the filter's NIS
  gate refused (multipath, crosstalk, poor model fit); NEES near 3 means a consistent filter.
scenario: ../scenarios/default.yaml
seed: 5
trials_per_point: 2
overrides:
  duration_s: 20
  feedback: truth
  sensors:
    encoders: {spec: sensors/encoders_pioneer.yaml}
    sonar: {spec: sensors/sonar_ring24.yaml, mount: {xyz: [0, 0, 0.1]}}
grid:
  sensors.sonar.sigma_fraction: [0.005, 0.02, 0.05]
  estimator:
    labels: [EKF, PF]
    values:
      - {type: ekf, prediction: {source: encoders, sensor: encoders}, updates: [sonar]}
      - {type: pf, particles: 500, prediction: {source: encoders, sensor: encoders}, updates: [sonar]}
metrics: [position_rmse_m, heading_rmse_rad, position_error_max_m, nees_mean, sensors.sonar.rejected]
