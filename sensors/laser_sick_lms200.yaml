# SICK LMS 200-like scanner: 180 deg at 0.5 deg (361 beams), 80 m, +-15 mm typical (sigma 5 mm),
# 10 mm range resolution, 30 m range on 10 % reflectivity, mirror at 75 rev/s.
type: laser_scanner
description: SICK LMS 200-like, 180 deg / 0.5 deg, 80 m, +-15 mm
rate_hz: 25
fov_deg: 180
resolution_deg: 0.5
min_range_m: 0.0
max_range_m: 80.0
detect_range_m: 30.0
detect_reflectivity: 0.1
mixed_pixels: true
beam_divergence_deg: 0.25
mixed_pixel_threshold_m: 0.05
scan_period_s: 0.01333
noise:
  - {type: white, sigma: 0.005}
  - {type: quantization, resolution: 0.01}
