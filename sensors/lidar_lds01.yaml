# A 360-degree rotating lidar, TurtleBot3 LDS-01-like: 360 beams at 1 deg, 0.12-3.5 m, 5 scans/s.
# The head turns once per scan_period_s and takes the beams in turn; 0 here (all beams at the
# scan time), 0.2 s for the real rotating head (scenarios/estimation_clutter_rotating.yaml).
# Accuracy: +-15 mm below 0.5 m and +-5 % above in the data sheet; modelled as 1 % of the range
# plus 5 mm white noise, 1 mm resolution.  Dark or glassy surfaces drop out beyond
# detect_range_m * sqrt(rho cos(psi) / 0.1).
type: laser_scanner
description: 360 deg / 1 deg rotating lidar, 0.12-3.5 m (LDS-01-like)
rate_hz: 5
fov_deg: 360
resolution_deg: 1.0
min_range_m: 0.12
max_range_m: 3.5
detect_range_m: 6.0
detect_reflectivity: 0.1
mixed_pixels: false
scan_period_s: 0.0
sigma_fraction: 0.01
noise:
  - {type: white, sigma: 0.005}
  - {type: quantization, resolution: 0.001}
