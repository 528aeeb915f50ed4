# Fibre-optic gyro (KVH DSP-1750-class), Allan-deviation terms (IEEE Std 952):
#   N  angle random walk 0.012 deg/sqrt(h)                      -> 3.49e-6 rad/sqrt(s)
#   B  bias instability 0.05 deg/h, flat from 100 s to 1e5 s    -> 2.42e-7 rad/s
#      (the white line N / sqrt(tau) meets 0.664 B only at tau = 470 s: the flat minimum shows
#      at tau of hours, so a log of days reads it)
#   K  rate random walk: not stated by the datasheet, none here
#   turn-on bias 1 deg/h (1 sigma)  -> 4.85e-6 rad/s
#   scale factor 50 ppm (1 sigma); range +-490 deg/s -> 8.55 rad/s; integrated heading output
type: gyro
description: fibre-optic gyro, 100 Hz, 0.05 deg/h bias instability, integrated heading
rate_hz: 100
turn_on_bias_sigma_rad_s: 4.85e-6
arw_rad_per_sqrt_s: 3.49e-6
bias_instability_rad_s: 2.42e-7
bias_instability_tau_s: [100, 1.0e+5]
scale_factor_sigma: 5.0e-5
range_rad_s: 8.55
output: rate_and_heading
