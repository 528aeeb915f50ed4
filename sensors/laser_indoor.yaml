# A small indoor scanner (Hokuyo-class): 270 deg at 0.25 deg (1081 beams), 5.6 m, 10 scans/s.
type: laser_scanner
description: indoor scanner, 270 deg / 0.25 deg, 5.6 m
rate_hz: 10
fov_deg: 270
resolution_deg: 0.25
min_range_m: 0.02
max_range_m: 5.6
detect_range_m: 4.0
detect_reflectivity: 0.1
mixed_pixels: true
beam_divergence_deg: 0.3
mixed_pixel_threshold_m: 0.05
scan_period_s: 0.1
sigma_fraction: 0.0
noise:
  - {type: white, sigma: 0.01}
  - {type: quantization, resolution: 0.001}
