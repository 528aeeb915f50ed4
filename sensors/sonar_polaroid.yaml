# Polaroid 6500-series electrostatic transducer (the classic mobile-robot sonar, book Sec 4.4.1).
# Beam from the transducer: active radius 19.2 mm at 49.4 kHz -> mu a = 17.4, 3 dB angle 10.7 deg,
# main lobe to the first null at +-12.7 deg (the book's "cone of about 15-30 deg").
# Range gate 12 cm - 5 m and 98-99.1 % accuracy (book L3133): sigma = 1 % of the range.
type: sonar
description: Polaroid 6500-type sonar, 49.4 kHz, 12 cm - 5 m, about 20 readings/s
rate_hz: 20
frequency_hz: 49400
transducer_radius_m: 0.0192
min_range_m: 0.12
max_range_m: 5.0
sampling: cone
ray_spacing_deg: 0.5
coarse_spacing_deg: 2.0
side_lobes: false
detection_range_m: 10.0
max_bounces: 2
assumed_temperature_K: 293.15
sigma_fraction: 0.01
noise:
  - {type: quantization, resolution: 0.001}
