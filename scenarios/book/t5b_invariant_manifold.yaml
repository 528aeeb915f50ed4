# T5b (Sec 13.5, 6.117a): kinematic invariant-manifold law C13 from (-1.5, 4, -2.3 rad) to the
# origin, k1 = 4, k2 = 10, dt = 0.01 s; P(t) = P(0) e^{-8t}, s(t) = s(0) e^{-10t}.
# Shifted by (+1, -1.5) to stay inside the room: goal (1, -1.5, 0), start (-0.5, 2.5, -131.78 deg).
name: t5b_invariant_manifold
world: calibration
# The law asks for ~9 rad/s at the start: the robot has no wheel limits (robots/diff_drive.yaml's
# 20 rad/s, 40 rad/s^2 would saturate it and break the exact decays).
robot: {model: diff_drive, geometry: {wheel_radius_m: 0.05, half_track_m: 0.15}, footprint: {shape: circle, radius_m: 0.2, height_m: 0.15}}
start_pose: [-0.5, 2.5, -131.78029288008658]
duration_s: 3
seed: 1
physics_rate_hz: 100
feedback: estimate
estimator: {type: truth}
controller: {type: invariant_manifold, rate_hz: 100, k1: 4.0, k2: 10.0}
reference: {type: goal, pose: [1.0, -1.5, 0.0]}
