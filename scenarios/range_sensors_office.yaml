# Every range sensor on a Pioneer-like robot in the office hall: the Pioneer 16-sonar
# layout, a 24-sonar ring, a single Polaroid sonar, a SICK LMS 200-like scanner (also as a pole
# landmark extractor), the indoor scanner, and phase-shift and Sharp-type IR rangers.  The
# Lyapunov tracker drives on the true pose.  Try:
#   wmr-sense sense scenarios/range_sensors_office.yaml --at 14,3.75,0 --plot range.png
name: range_sensors_office
description: sonar arrays, laser scanners and IR rangers ray-cast in the office hall
world: office
robot: robots/pioneer.yaml
start_pose: [14.0, 3.75, 26.57]
duration_s: 20
seed: 4
physics_rate_hz: 100
log_rate_hz: 20
feedback: truth
sensors:
  sonar_pioneer: {spec: sensors/sonar_pioneer16.yaml}
  sonar_ring: {spec: sensors/sonar_ring24.yaml, mount: {xyz: [0, 0, 0.1]}}
  sonar_front: {spec: sensors/sonar_polaroid.yaml, mount: {xyz: [0.2, 0, 0.3]}}
  laser: {spec: sensors/laser_sick_lms200.yaml, mount: {xyz: [0.15, 0, 0.35]}}
  laser_poles: {spec: sensors/laser_sick_lms200.yaml, mount: {xyz: [0.15, 0, 0.35]},
                overrides: {type: laser_landmarks}}
  laser_indoor: {spec: sensors/laser_indoor.yaml, mount: {xyz: [0.0, 0, 0.45]}}
  ir_front: {spec: sensors/ir_phase.yaml, mount: {xyz: [0.22, 0, 0.15]}}
  ir_left: {spec: sensors/ir_sharp_gp2d12.yaml, mount: {xyz: [0, 0.19, 0.15], rpy_deg: [0, 0, 90]}}
estimator: {type: truth}
controller: {type: lyapunov_tracking, rate_hz: 20, K_x: 1.0, K_phi: 3.0}
reference: {type: figure_eight, center: [14.0, 3.75], half_length_m: 3.0, half_width_m: 1.5, period_s: 60}
