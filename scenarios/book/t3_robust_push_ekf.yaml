# T3 (Sec 13.3), estimate-fed: Lyapunov-robust tracking (C21, 7.101-7.112) of a circle under a constant push
# F = -200 N along the body x (the book's value; it gives no mass: m = 100 kg is used, so the push
# is 2 m/s^2, below rho = 3 m/s^2).  Robust gain 0.96 as the book's K_rob; the nominal comparison:
# --set controller.K1=0.16 --set controller.K2=0.16 --set controller.rho_m_s2=0 (a persistent deviation).
# Fed by an EKF (encoder odometry + the calibration room's ceiling beacons): the torque law reads
# the estimated pose and the velocities from the encoders (--set feedback=truth to compare).
name: t3_robust_push_ekf
world: calibration
robot: {model: diff_drive_dynamic, geometry: {wheel_radius_m: 0.05, half_track_m: 0.2, mass_kg: 100.0, inertia_kg_m2: 20.0,
                                               push: {force_N: -200.0}},
        footprint: {shape: circle, radius_m: 0.2, height_m: 0.2}}
start_pose: [1.3, 0.0, 90.0]
duration_s: 30
seed: 1
physics_rate_hz: 200
feedback: estimate
estimator: estimators/ekf_odometry_beacons.yaml
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml}
  beacons: {spec: sensors/beacon_ultrasonic.yaml, mount: {xyz: [0, 0, 0.15]}}
controller: {type: lyapunov_robust, rate_hz: 100, c_m: 0.2, K1: 0.96, K2: 0.96, rho_m_s2: 3.0, smoothing: 0.01}
reference: {type: circle, center: [0.0, 0.0], radius_m: 1.5, speed_m_s: 0.5}
