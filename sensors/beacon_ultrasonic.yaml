# Ultrasonic beacon ranger (book Sec 12.6.2): time-of-flight ranges to ceiling transmitters,
# 2 cm noise, 1 mm resolution, 15 m reach, 5 Hz.
type: beacon_ranger
description: ultrasonic beacon ranger, 2 cm
rate_hz: 5
max_range_m: 15
noise:
- {type: white, sigma: 0.02}
- {type: quantization, resolution: 0.001}
