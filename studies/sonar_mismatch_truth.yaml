# What happens when the real sonar noise differs from what the filter assumes?  The EKF corrects
# wheel-encoder odometry with the 24-sonar ring matched against the office map and always assumes
# 1 % range noise (sigma = 0.01 x range); the simulated ring's true noise is swept from 0.5 % to
# 5 %.  Below 1 % the filter is pessimistic (NEES under 3), above it optimistic (NEES rises,
# more readings fail the NIS gate).  Ground-truth control on the figure-eight.
name: sonar_mismatch_truth
description: >
  True sonar noise swept (0.5 %, 1 %, 2 %, 5 % of the range) with the EKF's assumed sonar noise
  fixed at 1 %: the filter's R is its assumption, the readings the truth.  NEES near 3 is a
  consistent filter; NEES well above 3 an optimistic one (its R too small for the real noise).
scenario: ../scenarios/default.yaml
seed: 14
trials_per_point: 3
overrides:
  duration_s: 15
  feedback: truth
  sensors:
    encoders: {spec: sensors/encoders_pioneer.yaml}
    sonar: {spec: sensors/sonar_ring24.yaml, mount: {xyz: [0, 0, 0.1]}}
  estimator:
    type: ekf
    prediction: {source: encoders, sensor: encoders}
    updates: [{sensor: sonar, assumed: {sigma_fraction: 0.01}}]
grid:
  sensors.sonar.sigma_fraction: [0.005, 0.01, 0.02, 0.05]
metrics: [position_rmse_m, heading_rmse_rad, nees_mean, nees_share_in_band, sensors.sonar.rejected]
