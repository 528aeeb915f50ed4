# Declared noise figures of the shipped presets in sensors/, as their datasheets (or the book) state
# them, in the datasheet's own units.  `wmr-sense noise-id` on a long static log simulated from each preset
# must find them (tests/test_noise_id_presets.py; docs/noise_id.md).
#
# Gyros (IEEE Std 952 Allan-deviation terms): N angle random walk, B bias instability (flat
# minimum of the Allan deviation / 0.664, flat over flat_tau_s), K rate random walk.
gyro_mems:
  source: consumer MEMS gyro datasheet (MPU-6050 class; B and K typical of the class), as in sensors/gyro_mems.yaml
  arw_deg_per_s_per_sqrt_hz: 0.005          # noise density; = deg/sqrt(s)
  bias_instability_deg_per_h: 10.0
  flat_tau_s: [10, 3000]
  rrw_deg_per_h_per_sqrt_h: 10.0
gyro_fog:
  source: fibre-optic gyro datasheet (KVH DSP-1750 class), as in sensors/gyro_fog.yaml
  arw_deg_per_sqrt_h: 0.012
  bias_instability_deg_per_h: 0.05
  flat_tau_s: [100, 100000]
  rrw_deg_per_h_per_sqrt_h: 0.0             # not stated by the datasheet
# Range sensors: standard deviation of a reading against the true distance d,
# sigma(d) = sqrt(white_m^2 + (fraction d)^2 + resolution_m^2 / 12).
laser_indoor:
  source: Hokuyo-class indoor scanner, 10 mm (1 sigma), 1 mm resolution
  white_m: 0.010
  fraction: 0.0
  resolution_m: 0.001
laser_sick_lms200:
  source: SICK LMS 200 datasheet, +-15 mm typical (sigma 5 mm), 10 mm resolution
  white_m: 0.005
  fraction: 0.0
  resolution_m: 0.010
sonar_polaroid:
  source: book Sec 4.4.1 (L3133) 98-99.1 % accuracy -> 1 % of the range; 1 mm resolution
  white_m: 0.0
  fraction: 0.01
  resolution_m: 0.001
sonar_pioneer16:
  source: Polaroid-type transducers, as sonar_polaroid
  white_m: 0.0
  fraction: 0.01
  resolution_m: 0.001
sonar_ring24:
  source: book L3113-3115 ring of 24 sonars, 1 % of the range; 1 mm resolution
  white_m: 0.0
  fraction: 0.01
  resolution_m: 0.001
# IR rangers: their noise is not a fixed sigma(d) but the device's physics (docs/sensors.md):
ir_phase:
  source: book Sec 4.4.3 (L3167-3169) phase-shift ranger; phase noise 0.002 rad at unit return amplitude
  phase_sigma_rad: 0.002                 # sigma(D) = lambda_mod/(4 pi) phase_sigma / sqrt(f cos(psi) / D^2)
  resolution_m: 0.001
ir_sharp_gp2d12:
  source: Sharp GP2D12 response curve (voltage vs distance) with a noise fraction of the voltage per row
  voltage_table: response                # sigma(D) = fraction(D) V(D) / |dV/dD| from the file's table
# Compasses: white heading noise and the output step.
compass_analog8:
  source: book Sec 4.6.2 (L3585) analog compass distinguishing 8 directions; 2 deg noise
  noise_sigma_deg: 2.0
  resolution_deg: 45.0
compass_digital:
  source: book Sec 4.6.2 digital compass, 1 deg resolution; 0.5 deg noise
  noise_sigma_deg: 0.5
  resolution_deg: 1.0
# Wheel encoders: counts per revolution (lines x quadrature), slip density, diameter ratio e_d = d_R/d_L.
encoders_pioneer:
  source: 500-line quadrature encoders (2000 counts/rev), 2 mm/sqrt(m) slip
  counts_per_rev: 2000
  slip_m_per_sqrt_m: 0.002
  diameter_ratio: 1.0
encoders_umbmark:
  source: Borenstein's UMBmark calibration example, e_d = 1.002, no slip
  counts_per_rev: 2000
  slip_m_per_sqrt_m: 0.0
  diameter_ratio: 1.002
