# Consumer MEMS yaw-rate gyro (MPU-6050-class, +-250 deg/s range, 16-bit):
#   noise density 0.005 deg/s/sqrt(Hz)      -> arw 8.73e-5 rad/sqrt(s)
#   bias instability ~10 deg/h, tau ~100 s   -> 4.85e-5 rad/s
#   turn-on bias after calibration ~0.1 deg/s (1 sigma)  -> 1.745e-3 rad/s
#   scale factor tolerance 1 % (1 sigma);  resolution 250/32768 deg/s -> 1.332e-4 rad/s
type: gyro
description: consumer MEMS gyro, 100 Hz, ~10 deg/h bias instability
rate_hz: 100
turn_on_bias_sigma_rad_s: 1.745e-3
bias_instability_rad_s: 4.85e-5
bias_tau_s: 100
arw_rad_per_sqrt_s: 8.73e-5
scale_factor_sigma: 0.01
resolution_rad_s: 1.332e-4
range_rad_s: 4.363
