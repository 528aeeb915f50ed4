# The converse of sonar_mismatch_truth.yaml: the simulated sonar ring's noise is fixed at 2 % of
# the range and the EKF's assumption about it is swept.  Assuming less noise than there is
# (0.5 %, 1 %) makes the filter optimistic - NEES far above 3 and more gated readings; assuming
# more (5 %) makes it pessimistic.  Ground-truth control on the figure-eight.
name: sonar_mismatch_assumed
description: >
  The EKF's assumed sonar noise swept (0.5 %, 1 %, 2 %, 5 % of the range) against a true noise
  of 2 %: the filter is optimistic (NEES well above 3) when it assumes less noise than the
  sensor has, consistent when it assumes the truth, and pessimistic (NEES below 3) above it.
scenario: ../scenarios/default.yaml
seed: 14
trials_per_point: 3
overrides:
  duration_s: 15
  feedback: truth
  sensors:
    encoders: {spec: sensors/encoders_pioneer.yaml}
    sonar: {spec: sensors/sonar_ring24.yaml, mount: {xyz: [0, 0, 0.1]}}
  sensors.sonar.sigma_fraction: 0.02
grid:
  estimator:
    labels: [assumes 0.5 %, assumes 1 %, assumes 2 %, assumes 5 %]
    values:
      - {type: ekf, prediction: {source: encoders, sensor: encoders}, updates: [{sensor: sonar, assumed: {sigma_fraction: 0.005}}]}
      - {type: ekf, prediction: {source: encoders, sensor: encoders}, updates: [{sensor: sonar, assumed: {sigma_fraction: 0.01}}]}
      - {type: ekf, prediction: {source: encoders, sensor: encoders}, updates: [{sensor: sonar, assumed: {sigma_fraction: 0.02}}]}
      - {type: ekf, prediction: {source: encoders, sensor: encoders}, updates: [{sensor: sonar, assumed: {sigma_fraction: 0.05}}]}
metrics: [position_rmse_m, heading_rmse_rad, nees_mean, nees_share_in_band, sensors.sonar.rejected]
