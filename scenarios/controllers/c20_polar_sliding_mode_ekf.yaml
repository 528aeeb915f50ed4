# C20 (Sec 7.5): polar sliding mode (pole at (-6, -1), so the heading is never tangent to a circle about it), a line.
# Estimate-fed twin of c20_polar_sliding_mode.yaml (--set feedback=truth for the truth-fed run,
# same seed): an EKF from encoder odometry (read at the 500 Hz control rate) and the 4 ceiling
# beacons; shifted by (+0.5, -2.5): start (-2.5, -2.4, 5 deg), line from (-2.5, -2.5), pole
# (-5.5, -3.5); 3-4 beacons in sight over the 10 s run.
name: c20_polar_sliding_mode_ekf
world: calibration
robot: {model: diff_drive_dynamic, geometry: {wheel_radius_m: 0.05, half_track_m: 0.2, mass_kg: 10.0, inertia_kg_m2: 2.0,
        c1_N_s: 0.5, c2_N_m_s: 0.05, push: {force_N: -3.0}}, footprint: {shape: circle, radius_m: 0.2, height_m: 0.2}}
start_pose: [-2.5, -2.4, 5.0]
duration_s: 10
seed: 1
physics_rate_hz: 500
feedback: estimate
estimator: estimators/ekf_odometry_beacons_calibration.yaml
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml, rate_hz: 500}
  beacons: {spec: sensors/beacon_ultrasonic.yaml, mount: {xyz: [0, 0, 0.15]}}
controller: {type: polar_sliding_mode, rate_hz: 500, boundary_layer: 0.05, K1: 1.0, K2: 1.0, model_mass_kg: 12.0, model_inertia_kg_m2: 2.4, origin: [-5.5, -3.5]}
reference: {type: line, start: [-2.5, -2.5], heading_deg: 0, speed_m_s: 0.5}
