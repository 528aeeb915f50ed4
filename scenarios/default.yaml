# The default scenario: a Pioneer-like differential-drive robot tracks a figure-eight in the
# office world's open hall with the book's Lyapunov controller (C1, 5.57).
name: default
description: differential drive tracking a figure-eight in the office hall
world: office
robot: robots/pioneer.yaml
start_pose: [14.0, 3.75, 26.57]     # on the figure-eight at t = 0, heading along its tangent
duration_s: 60
seed: 1
physics_rate_hz: 100
log_rate_hz: 20
feedback: estimate
sensors: {}
estimator: {type: truth}
controller: {type: lyapunov_tracking, rate_hz: 20, K_x: 1.0, K_phi: 3.0}
reference: {type: figure_eight, center: [14.0, 3.75], half_length_m: 3.0, half_width_m: 1.5, period_s: 60}
