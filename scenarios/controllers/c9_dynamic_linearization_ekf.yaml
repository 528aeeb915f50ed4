# C9 (Sec 6.3.2): dynamic feedback linearization on the dynamic diff drive, a waypoint spline.
# Estimate-fed twin of c9_dynamic_linearization.yaml (--set feedback=truth for the truth-fed run,
# same seed): an EKF from encoder odometry (read at the 100 Hz control rate: the torque stage
# feeds back v, omega) and the 4 ceiling beacons; shifted by (-1.5, -0.75): start
# (-4.5, -1.75, 0), waypoints from (-4.5, -1.75) to (1.5, -0.25), where 3-4 beacons are in sight.
name: c9_dynamic_linearization_ekf
world: calibration
robot: {model: diff_drive_dynamic, geometry: {wheel_radius_m: 0.05, half_track_m: 0.2, mass_kg: 10.0, inertia_kg_m2: 2.0, c1_N_s: 0.5, c2_N_m_s: 0.05}, footprint: {shape: circle, radius_m: 0.2, height_m: 0.2}}
start_pose: [-4.5, -1.75, 0.0]
duration_s: 16
seed: 1
physics_rate_hz: 200
feedback: estimate
estimator: estimators/ekf_odometry_beacons_calibration.yaml
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml, rate_hz: 100}
  beacons: {spec: sensors/beacon_ultrasonic.yaml, mount: {xyz: [0, 0, 0.15]}}
controller: {type: dynamic_linearization, rate_hz: 100, K0: 8.0, K1: 12.0, K2: 6.0}
reference: {type: spline, waypoints: [[-4.5, -1.75], [-2.5, -0.75], [-0.5, -1.25], [1.5, -0.25]], speed_m_s: 0.5, ramp_s: 2.0}
