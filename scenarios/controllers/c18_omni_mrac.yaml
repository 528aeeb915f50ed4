# C18 (book Sec 7.3.3): the MRAC parameter adaptation (7.57)-(7.63) of the omnidirectional robot's
# (3.77) model, combined with C7's resolved-acceleration law (Table 5.1 gains), as the book
# proposes.  The law starts from a model with twice the mass and inertia of the Watanabe robot
# (M = 18.8 kg, I_Q = 22.5 kg m^2) and tracks a figure-eight (2 m x 1 m, 8 s, heading along the
# path).  The book gives no example; `--set controller.adapt=false` is the non-adaptive C7 with
# the same wrong model.
name: c18_omni_mrac
world: open_plane
robot: {model: omni3_dynamic, geometry: {}, footprint: {shape: circle, radius_m: 0.21, height_m: 0.2}}
start_pose: [0.0, 0.0, 0.0]
duration_s: 20
seed: 1
physics_rate_hz: 200
feedback: truth
estimator: {type: truth}
controller: {type: omni_mrac, rate_hz: 100, model_mass_kg: 18.8, model_inertia_kg_m2: 22.5, gamma: [50, 50, 50, 50, 50],
             a_m: 20, K_p_phi: 2.25, K_v_phi: 3.0, K_p_xdot: 10.0, K_i_xdot: 25.0, K_p_ydot: 10.0, K_i_ydot: 25.0}
reference: {type: figure_eight, center: [0.0, 0.0], half_length_m: 1.0, half_width_m: 0.5, period_s: 8.0}
