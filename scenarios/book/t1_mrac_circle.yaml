# T1 (Sec 13.2): MRAC (C17, 7.35-7.41) around the C1 kinematic law, K_x = K_phi = K_y = 5,
# gamma = 10; true m = 1 kg, I = 0.5 kg m^2, the controller starts from the wrong m^ = 4, I^ = 2.
# The book does not state its reference: a unit circle about the room centre (0, 0) is used.
# Book (Fig 13.1): errors converge at 3 s with the true m, I; with m = 4, I = 2 the non-adaptive
# law needs 10 s and the adaptive one about 4 s (compare: --set controller.adapt=false).
name: t1_mrac_circle
world: calibration
robot: {model: diff_drive_dynamic, geometry: {wheel_radius_m: 0.05, half_track_m: 0.2, mass_kg: 1.0, inertia_kg_m2: 0.5},
        footprint: {shape: circle, radius_m: 0.15, height_m: 0.2}}
start_pose: [0.0, 0.0, 0.0]
duration_s: 15
seed: 1
physics_rate_hz: 200
feedback: estimate
estimator: {type: truth}
controller: {type: mrac, rate_hz: 200, K_x: 5, K_phi: 5, K_y: 5, gamma: [10, 10, 10, 10], mass0_kg: 4.0, inertia0_kg_m2: 2.0}
reference: {type: circle, center: [0.0, 0.0], radius_m: 1.0, speed_m_s: 0.5}
