# Gain study of the book's Lyapunov tracker C1 (5.57) on the default scenario: the robot starts
# 0.5 m beside the figure-eight, heading 30 deg off, and must converge onto it.  Ground-truth
# feedback, no sensors and the truth estimator, so every trial of a point is the same: one seed
# per point.
name: lyapunov_gains
description: >
  How the gains K_x and K_phi of the Lyapunov tracking controller C1 (Tzafestas eq. 5.57) trade
  convergence against overshoot, for a differential-drive robot that starts off the
  figure-eight reference in the office hall (ground-truth feedback, 20 s).
scenario: ../scenarios/default.yaml
seed: 2026
trials_per_point: 1
overrides:
  duration_s: 20
  feedback: truth
  sensors: {}
  estimator: {type: truth}
  start_pose: [14.0, 3.25, 56.57]
grid:
  controller.K_x: [0.3, 1.0, 3.0]
  controller.K_phi: [1.0, 3.0, 9.0]
metrics: [tracking_rms_m, tracking_final_m, tracking_max_m, tracking_heading_rms_rad, completed]
