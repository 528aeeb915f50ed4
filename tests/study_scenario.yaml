# Base scenario of the study tests (independent of scenarios/default.yaml, which may change):
# the C1 Lyapunov tracker on the figure-eight in the office hall, no sensors, truth estimator.
# The tests add wheel encoders and dead reckoning through study overrides.
name: study_test
world: office
robot: robots/pioneer.yaml
start_pose: [14.0, 3.75, 26.57]
duration_s: 60
seed: 1
physics_rate_hz: 100
log_rate_hz: 20
feedback: estimate
sensors: {}
estimator: {type: truth}
controller: {type: lyapunov_tracking, rate_hz: 20, K_x: 1.0, K_phi: 3.0}
reference: {type: figure_eight, center: [14.0, 3.75], half_length_m: 3.0, half_width_m: 1.5, period_s: 60}
