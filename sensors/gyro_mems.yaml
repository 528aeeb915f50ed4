# Consumer MEMS yaw-rate gyro (MPU-6050-class, +-250 deg/s range, 16-bit), Allan-deviation terms
# (IEEE Std 952):
#   N  noise density 0.005 deg/s/sqrt(Hz) (datasheet)          -> arw 8.73e-5 rad/sqrt(s)
#   B  bias instability ~10 deg/h, flat from 10 s to 3000 s     -> 4.85e-5 rad/s
#   K  rate random walk ~10 deg/h/sqrt(h)                       -> 8.08e-7 rad/s/sqrt(s)
#      (B and K: typical of the class in published Allan plots; the datasheet states neither)
#   turn-on bias after calibration ~0.1 deg/s (1 sigma)         -> 1.745e-3 rad/s
#   scale factor tolerance 1 % (1 sigma);  resolution 250/32768 deg/s -> 1.332e-4 rad/s
type: gyro
description: consumer MEMS gyro, 100 Hz, ~10 deg/h bias instability
rate_hz: 100
turn_on_bias_sigma_rad_s: 1.745e-3
arw_rad_per_sqrt_s: 8.73e-5
bias_instability_rad_s: 4.85e-5
bias_instability_tau_s: [10, 3000]
rrw_rad_s_per_sqrt_s: 8.08e-7
scale_factor_sigma: 0.01
resolution_rad_s: 1.332e-4
range_rad_s: 4.363
