# Sharp GP2D12-like triangulation IR ranger: 10-80 cm, non-linear voltage output (rows:
# distance_m, voltage_V, noise fraction of the voltage); the peak at 8 cm makes nearer targets
# fold back to a farther reading.
type: ir_triangulation
description: Sharp GP2D12-like triangulation IR, 10-80 cm, analog output
rate_hz: 25
min_range_m: 0.10
max_range_m: 0.80
min_amplitude: 0.05
response:
  - [0.00, 0.30, 0.0]
  - [0.02, 1.00, 0.01]
  - [0.05, 2.00, 0.01]
  - [0.08, 2.60, 0.01]
  - [0.10, 2.45, 0.01]
  - [0.15, 1.95, 0.01]
  - [0.20, 1.55, 0.01]
  - [0.30, 1.05, 0.015]
  - [0.40, 0.82, 0.015]
  - [0.50, 0.68, 0.02]
  - [0.60, 0.57, 0.02]
  - [0.70, 0.48, 0.025]
  - [0.80, 0.42, 0.03]
