# Heading-error growth of gyro-only integration against the closed forms: an EKF whose heading
# increment is the integrated gyro rate (no heading fixes), on the figure-eight under truth feedback,
# over a grid of angle random walk N and a Gauss-Markov bias.  Turn-on bias, bias instability,
# rate random walk, scale factor and quantization are switched off so the closed forms of the
# swept pieces are the whole truth:
# var psi(t) = N^2 t + 2 sigma^2 tau_c^2 (t/tau_c - 1 + e^(-t/tau_c)) (docs/noise_id.md).
name: gyro_heading_growth
description: >
  Heading error of gyro-only integration against its closed forms: a differential-drive robot on
  the figure-eight, an EKF predicting with encoder distances and the gyro's integrated rate and no
  heading fixes, for 30 s, over angle random walk N (the MEMS preset's, 4x and 16x) and a
  Gauss-Markov bias (none, or 0.1 deg/s with a 20 s correlation time).
scenario: ../scenarios/default.yaml
seed: 41
trials_per_point: 10
overrides:
  duration_s: 30
  feedback: truth
  sensors:
    encoders: {spec: sensors/encoders_pioneer.yaml}
    gyro:
      spec: sensors/gyro_mems.yaml
      mount: {xyz: [0, 0, 0.2]}
      overrides: {turn_on_bias_sigma_rad_s: 0.0, scale_factor_sigma: 0.0, resolution_rad_s: null,
                  bias_instability_rad_s: 0.0, rrw_rad_s_per_sqrt_s: 0.0, gauss_markov_tau_s: 20.0}
  estimator: {type: ekf, prediction: {source: encoders, sensor: encoders, gyro: gyro}}
grid:
  sensors.gyro.arw_rad_per_sqrt_s:
    values: [8.73e-5, 3.49e-4, 1.396e-3]
    labels: ["0.005 deg/s/sqrt(Hz)", "0.02 deg/s/sqrt(Hz)", "0.08 deg/s/sqrt(Hz)"]
  sensors.gyro.gauss_markov_sigma_rad_s:
    values: [0.0, 1.745e-3]
    labels: ["no bias", "0.1 deg/s, 20 s"]
metrics: [heading_rmse_rad, position_rmse_m, position_error_final_m]
