# T8 (Sec 5.7 / Example 5.5): C8 computed-torque PD (5.113-5.114), Table 5.2 gains on the Watanabe omni robot
# (I_Q = 11.25, I_o = 0.02108, beta = 5.983e-6, M = 9.4, L = 0.178, r = 0.0245, K = 1; (3.77) with the
# a1/b2 corrections).  Azimuth pi/4 at 0.05 m/s with 2 s sinusoidal ramps for 20 s; heading 0 until
# 10 s, then uniformly to pi/2 at 20 s..
# Estimate-fed twin (--set feedback=truth for the truth-fed run, same seed): an EKF from the three
# wheel encoders (omni odometry, the inverse of (12.23); read at the 100 Hz control rate, the PD
# loop feeds back x', y', phi') and the 4 ceiling beacons; shifted by (-1.5, -2.5), where all four
# beacons are in sight (at the room centre the oblique wall hides one).
name: t8_omni_computed_torque_ekf
world: calibration
robot: {model: omni3_dynamic, geometry: {}, footprint: {shape: circle, radius_m: 0.21, height_m: 0.2}}
start_pose: [-1.5, -2.5, 0.0]
duration_s: 22
seed: 1
physics_rate_hz: 200
feedback: estimate
estimator: estimators/ekf_odometry_beacons_calibration.yaml
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml, rate_hz: 100}
  beacons: {spec: sensors/beacon_ultrasonic.yaml, mount: {xyz: [0, 0, 0.15]}}
controller: {type: omni_computed_torque, rate_hz: 100, K_px: 40, K_py: 30, K_pphi: 20, K_dx: 70, K_dy: 55, K_dphi: 10}
reference: {type: azimuth_line, start: [-1.5, -2.5], azimuth_deg: 45, speed_m_s: 0.05, ramp_s: 2.0, duration_s: 20.0,
            heading_keyframes: [[0, 0], [10, 0], [20, 90]]}
