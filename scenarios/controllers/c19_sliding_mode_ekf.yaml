# C19 (Sec 7.4): Cartesian sliding mode with boundary layer, circle, 20 % model mismatch, a constant -3 N push.
# Estimate-fed twin of c19_sliding_mode.yaml (--set feedback=truth for the truth-fed run, same
# seed): an EKF from encoder odometry (read at the 500 Hz control rate: the surfaces (7.80b,c)
# use the error rates, i.e. v, omega) and the 4 ceiling beacons; shifted by (+0.25, -2.75):
# circle about (0.25, -2.75), start (1.85, -2.75, 95 deg); 3-4 beacons in sight over the 10 s run.
name: c19_sliding_mode_ekf
world: calibration
robot: {model: diff_drive_dynamic, geometry: {wheel_radius_m: 0.05, half_track_m: 0.2, mass_kg: 10.0, inertia_kg_m2: 2.0,
        c1_N_s: 0.5, c2_N_m_s: 0.05, push: {force_N: -3.0}}, footprint: {shape: circle, radius_m: 0.2, height_m: 0.2}}
start_pose: [1.85, -2.75, 95.0]
duration_s: 10
seed: 1
physics_rate_hz: 500
feedback: estimate
estimator: estimators/ekf_odometry_beacons_calibration.yaml
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml, rate_hz: 500}
  beacons: {spec: sensors/beacon_ultrasonic.yaml, mount: {xyz: [0, 0, 0.15]}}
controller: {type: sliding_mode, rate_hz: 500, boundary_layer: 0.05, K1: 1.0, K2: 1.0, model_mass_kg: 12.0, model_inertia_kg_m2: 2.4}
reference: {type: circle, center: [0.25, -2.75], radius_m: 1.5, speed_m_s: 0.5}
