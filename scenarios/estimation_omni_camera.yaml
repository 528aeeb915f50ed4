# Estimator-in-the-loop with the hyperbolic omnidirectional camera of book Example 4.1: the
# Pioneer tracks a figure-eight in the office hall with the Lyapunov controller (C1, 5.57) fed by
# the EKF's estimate.  Prediction: encoder odometry (12.18-12.23).  Update: the bearings
# (azimuth, elevation) of the office's eight coloured wall landmarks, detected as colour blobs in
# the RENDERED 320 x 240 image (the same mirror imaged with 20 um pixels, rim at 120 px), each blob centroid disturbed by 0.5 px of
# white pixel noise and lifted through the mirror model; each seen landmark is also lost from a
# frame with probability 0.1, and walls hide the far ones (occlusion comes from the image).
# The camera runs at 5 frames/s, the controller at 20 Hz, the encoders at 50 Hz.  The filter's
# R for each landmark is the pixel noise carried through the lifting's Jacobian at the pixel
# where the estimate images it (docs/estimators.md, "Cameras in the loop").
# The figure-eight (2.5 m x 1.5 m half-extents) stays off the wet floor patch (x 16-17.6): with
# encoders alone a slip burst there is not observable until the next frames.
# Variants: the UKF (estimator.type=ukf), the analytic bearings of the same camera
# (sensors.omni.bearings.mode=analytic: the landmark centres projected, the same pixel noise):
#   wmr-sense run scenarios/estimation_omni_camera.yaml --set estimator.type=ukf
name: estimation_omni_camera
description: EKF in the loop - encoder odometry + landmark blobs detected in rendered hyperbolic omnidirectional images
world: office
robot: robots/pioneer.yaml
start_pose: [13.25, 3.75, 50.19]     # on the figure-eight at t = 0, heading along its tangent
duration_s: 30
seed: 1
physics_rate_hz: 100
log_rate_hz: 20
feedback: estimate
sensors:
  encoders: {spec: sensors/encoders_pioneer.yaml}
  omni:
    spec: sensors/omni_hyperbolic.yaml
    mount: {xyz: [0.0, 0.0, 0.5]}
    rate_hz: 5
    overrides:
      width: 320
      height: 240
      mirror: {design: {r_pixel: 120, t_pixel_m: 2.0e-5}}   # 20 um pixels: the same mirror, half the image
      bearings:
        mode: blobs
        sigma_deg: 0.0
        pixel_noise: [{type: white, sigma: 0.5}]
        missed_detection_prob: 0.1
estimator:
  type: ekf
  prediction: {source: encoders, sensor: encoders}
  updates: [omni]
  gate_probability: 0.99
  initial_sigma_xy_m: 0.05
  initial_sigma_phi_deg: 2.0
  extrapolate_belief: true             # the pose at the time asked, not at the last encoder reading (up to 20 ms old)
  process_noise:                       # the encoders' own slip, wheel by wheel (as estimation_pinhole_camera.yaml), plus
    wheel_slip_sigma_m_per_sqrt_m: 0.002   # the default time floors (2 mm/sqrt(s), 1 mrad/sqrt(s)): they keep the filter
    slip_sigma_m_per_sqrt_m: 0.0       # from averaging over the blob centroids' slowly varying error (without them its
    lateral_sigma_m_per_sqrt_m: 0.0    # 6-run ANEES was 4.1, 20 % of the time above the band)
    turn_sigma_rad_per_sqrt_rad: 0.0
    drift_sigma_rad_per_sqrt_m: 0.0
controller: {type: lyapunov_tracking, rate_hz: 20, K_x: 1.0, K_phi: 3.0}
reference: {type: figure_eight, center: [13.25, 3.75], half_length_m: 2.5, half_width_m: 1.5, period_s: 60}
