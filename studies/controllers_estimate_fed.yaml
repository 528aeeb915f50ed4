# Estimate-fed tracking: three of the book's kinematic trackers follow the figure-eight on the
# dead-reckoned pose (wheel encoders only) while the encoder slip noise grows.  The tracking
# error is measured on the true pose, so it includes the estimation error the controller obeys.
name: controllers_estimate_fed
description: >
  Estimation noise against estimate-fed tracking error for three kinematic tracking controllers
  of Tzafestas ch. 5 (Lyapunov C1 eq. 5.57, its Remark-2 generalization, and point
  linearization): each drives a differential-drive robot along the figure-eight using the
  pose dead-reckoned from slipping wheel encoders (15 s).
scenario: ../scenarios/default.yaml
seed: 17
trials_per_point: 2
overrides:
  duration_s: 15
  feedback: estimate
  sensors: {encoders: {spec: sensors/encoders_pioneer.yaml}}
  estimator: {type: odometry, encoders: encoders}
grid:
  sensors.encoders.slip_sigma_m_per_sqrt_m: [0.0, 0.02, 0.05]
  controller:
    labels: [Lyapunov C1, Lyapunov general, point linearization]
    values:
      - {type: lyapunov_tracking, rate_hz: 20, K_x: 1.0, K_phi: 3.0}
      - {type: lyapunov_tracking_general, rate_hz: 20}
      - {type: point_linearization, rate_hz: 20}
metrics: [tracking_rms_m, tracking_final_m, position_rmse_m]
