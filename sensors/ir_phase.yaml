# Phase-shift IR ranger (book Sec 4.4.3): 30 MHz modulation -> lambda_mod = 9.993 m, unambiguous
# to lambda_mod/2 = 4.997 m (book Problem 13: f < 30 MHz for 5 m).  Optical wavelength 850 nm (metadata).
type: ir_phase
description: phase-shift IR ranger, 30 MHz modulation, 850 nm LED
rate_hz: 50
modulation_frequency_hz: 3.0e7
min_range_m: 0.0
max_range_m: 4.99
phase_sigma_rad: 0.002
min_amplitude: 0.002
noise:
  - {type: quantization, resolution: 0.001}
