# T5a (Sec 13.5): parallel parking with the dynamic invariant-manifold law C14 (6.92a) from
# (0, 2, 0) to (0, 0, 0), k1 = 0.25, k2 = 0.75, k3 = 0.25 (they violate (6.92b): a warning at load),
# m = 10 kg, I = 15 kg m^2; the start is on the singular set x1 = x2 = 0, left with (6.132)
# (b = 1 m/s^2, not given in the book)..
# Estimate-fed twin of t5a_parallel_parking_dynamic.yaml (--set feedback=truth for the truth-fed
# run, same seed): an EKF from encoder odometry (read at the 100 Hz control rate) and the 4 ceiling
# beacons; shifted by (-0.5, -2.8): start (-0.5, -0.8, 0), goal (-0.5, -2.8, 0), where 3-4 beacons
# are in sight.  Measured: the escape and the approach follow the truth-fed run (at 25 s 1.9 cm
# from the goal, truth-fed 1.2 cm); later the robot does not settle but wanders within about
# +-8 cm along its heading (y within 6 mm): the law's k3 x3 x2 / P term, P -> 0, amplifies the
# estimate's 5 mm error near the goal (docs/controllers.md).
name: t5a_parallel_parking_dynamic_ekf
world: calibration
robot: {model: diff_drive_dynamic, geometry: {wheel_radius_m: 0.05, half_track_m: 0.2, mass_kg: 10.0, inertia_kg_m2: 15.0},
        footprint: {shape: circle, radius_m: 0.2, height_m: 0.2}}
start_pose: [-0.5, -0.8, 0.0]
duration_s: 60
seed: 1
physics_rate_hz: 100
feedback: estimate
estimator: estimators/ekf_odometry_beacons_calibration.yaml
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml, rate_hz: 100}
  beacons: {spec: sensors/beacon_ultrasonic.yaml, mount: {xyz: [0, 0, 0.15]}}
controller: {type: dynamic_invariant_manifold, rate_hz: 100, k1: 0.25, k2: 0.75, k3: 0.25, escape_accel_m_s2: 1.0, escape_ratio: 5.0}
reference: {type: goal, pose: [-0.5, -2.8, 0.0]}
