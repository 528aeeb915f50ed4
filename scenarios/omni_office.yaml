# A Pioneer-like robot with the hyperbolic omnidirectional camera of book Example 4.1 (mirror
# focus 0.5 m above the floor, on a mast) and a forward pinhole camera, tracking a figure-eight in the office
# hall; the cameras measure the bearings of the wall landmarks.
# Render a frame: wmr-sense render scenarios/omni_office.yaml --camera omni --at 14,3.75,0 --out omni.png
name: omni_office
description: omnidirectional + pinhole cameras on a differential-drive robot in the office hall
world: office
robot: robots/pioneer.yaml
start_pose: [14.0, 3.75, 26.57]
duration_s: 30
seed: 1
physics_rate_hz: 100
log_rate_hz: 20
feedback: estimate
sensors:
  omni:
    spec: sensors/omni_hyperbolic.yaml
    mount: {xyz: [0.0, 0.0, 0.5], rpy_deg: [0, 0, 0]}
  front:
    spec: sensors/camera_pinhole_vga.yaml
    mount: {xyz: [0.2, 0.0, 0.45], rpy_deg: [0, 5, 0]}
    rate_hz: 5
estimator: {type: truth}
controller: {type: lyapunov_tracking, rate_hz: 20, K_x: 1.0, K_phi: 3.0}
reference: {type: figure_eight, center: [14.0, 3.75], half_length_m: 3.0, half_width_m: 1.5, period_s: 60}
