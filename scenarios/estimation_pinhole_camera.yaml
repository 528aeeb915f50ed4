# Estimator-in-the-loop with a forward pinhole camera: the Pioneer tracks a figure-eight in the
# office hall with the Lyapunov controller (C1, 5.57) fed by the EKF's estimate.  Prediction:
# encoder odometry (12.18-12.23).  Update: the bearings (azimuth, elevation) of the office's
# coloured wall landmarks, detected as colour blobs in the RENDERED 320 x 240 image of the
# VGA camera's lens (3.6 mm, 11.2 um pixels: lambda = 321 px, 10.77, with its barrel distortion),
# each centroid disturbed by 0.5 px of white pixel noise and lifted through the lens model; each
# seen landmark is also lost from a frame with probability 0.1, and the field of view (53 deg)
# and the walls decide which landmarks are seen (on the turns of the figure often none).
# The camera runs at 10 frames/s, the controller at 20 Hz, the encoders at 50 Hz.  The filter's
# R for each landmark is the pixel noise carried through the lens lifting's Jacobian at the pixel
# where the estimate images it (docs/estimators.md, "Cameras in the loop").
# The figure-eight stays off the wet floor patch (x 16-17.6), as in estimation_omni_camera.yaml.
# The prediction assumes what the encoders do: independent slip of each wheel (process_noise
# below; docs/estimators.md, "Cameras in the loop", derives it), and the belief is extrapolated
# from the last encoder reading to the time it is asked for.
# Variants: the UKF (estimator.type=ukf), the analytic bearings of the same camera
# (sensors.front.bearings.mode=analytic: the landmark centres projected, the same pixel noise):
#   wmr-sense run scenarios/estimation_pinhole_camera.yaml --set estimator.type=ukf
name: estimation_pinhole_camera
description: EKF in the loop - encoder odometry + landmark blobs detected in rendered pinhole-camera images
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
  front:
    spec: sensors/camera_pinhole_vga.yaml
    mount: {xyz: [0.2, 0.0, 0.45]}
    rate_hz: 10
    overrides:
      width: 320
      height: 240
      pixel_size_m: 1.12e-5        # the same lens and field of view, half the image
      bearings:
        mode: blobs
        sigma_deg: 0.0
        pixel_noise: [{type: white, sigma: 0.5}]
        missed_detection_prob: 0.1
estimator:
  type: ekf
  prediction: {source: encoders, sensor: encoders}
  updates: [front]
  gate_probability: 0.99
  initial_sigma_xy_m: 0.0001           # the start pose is known; what is left is the first tick count's quantization
  initial_sigma_phi_deg: 0.03          #   (0.3 mm ticks: 0.1 mm along the track, 0.5 mrad in heading)
  extrapolate_belief: true             # the pose at the time asked, not at the last encoder reading (up to 20 ms old)
  process_noise:                       # the encoders' own slip model, wheel by wheel: each wheel's distance errs by
    wheel_slip_sigma_m_per_sqrt_m: 0.002   # N(0, (2 mm)^2 |ds_i|) (sensors/encoders_pioneer.yaml), nothing else
    slip_sigma_m_per_sqrt_m: 0.0
    lateral_sigma_m_per_sqrt_m: 0.0
    turn_sigma_rad_per_sqrt_rad: 0.0
    drift_sigma_rad_per_sqrt_m: 0.0
    pose_sigma_m_per_sqrt_s: 0.0
    heading_sigma_rad_per_sqrt_s: 0.0
controller: {type: lyapunov_tracking, rate_hz: 20, K_x: 1.0, K_phi: 3.0}
reference: {type: figure_eight, center: [13.25, 3.75], half_length_m: 2.5, half_width_m: 1.5, period_s: 60}
