# A ring of 24 sonars at 15 deg (book L3113: "24 sensors, each one mapping a cone of about 15 deg"),
# 3 dB beam 15 deg, radius 0.2 m at 0.3 m height.  Firing: 6 groups of 4 transducers 90 deg apart,
# 20 slots/s (book L3115: about 20 readings per second), so each transducer reads 3.3 times/s.
type: sonar_array
description: 24-sonar ring, 15 deg spacing, 3 dB beam 15 deg, 4 transducers per slot
rate_hz: 20
beam_width_deg: 15.0
min_range_m: 0.12
max_range_m: 5.0
sampling: cone
ray_spacing_deg: 0.5
coarse_spacing_deg: 2.0
detection_range_m: 10.0
max_bounces: 2
assumed_temperature_K: 293.15
sigma_fraction: 0.01
noise:
  - {type: quantization, resolution: 0.001}
ring: {count: 24, radius_m: 0.2, height_m: 0.3, start_deg: 0.0}
groups:
  - [0, 6, 12, 18]
  - [1, 7, 13, 19]
  - [2, 8, 14, 20]
  - [3, 9, 15, 21]
  - [4, 10, 16, 22]
  - [5, 11, 17, 23]
crosstalk: true
