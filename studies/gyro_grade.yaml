# Heading from a gyro: an EKF predicts with the wheel encoders' distance and the gyro's rate,
# comparing a consumer MEMS gyro with a fibre-optic one (sensors/gyro_*.yaml).  Ground-truth
# control on the figure-eight; no absolute heading updates, so the heading error is the gyro's.
name: gyro_grade
description: >
  Gyro grade against heading error: an EKF dead-reckons a differential-drive robot on the
  figure-eight from wheel-encoder distances and the heading rate of either a consumer MEMS gyro
  (about 10 deg/h bias instability) or a fibre-optic gyro (0.05 deg/h), with no absolute
  heading fixes, for 20 s.
scenario: ../scenarios/default.yaml
seed: 31
trials_per_point: 4
overrides:
  duration_s: 20
  feedback: truth
  sensors:
    encoders: {spec: sensors/encoders_pioneer.yaml}
    gyro: {spec: sensors/gyro_mems.yaml, mount: {xyz: [0, 0, 0.2]}}
  estimator: {type: ekf, prediction: {source: encoders, sensor: encoders, gyro: gyro}}
grid:
  sensors.gyro.spec:
    values: [sensors/gyro_mems.yaml, sensors/gyro_fog.yaml]
    labels: [MEMS, fibre-optic]
metrics: [heading_rmse_rad, position_rmse_m, position_error_final_m]
