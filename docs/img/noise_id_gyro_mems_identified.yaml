# Gyro identified from gyro_mems_static.csv by wmr-sense noise-id (overlapping Allan deviation).
# Fit of white + bias instability + random walk: N = 8.736e-05 rad/sqrt(s), B = 4.854e-05 rad/s flat from 6.31 s to 63.1 s, K = 0 rad/s/sqrt(s) (rms log misfit 0.0208).  <- this file
# Fit of white + Gauss-Markov + random walk: N = 8.745e-05 rad/sqrt(s), GM sigma = 6.227e-05 rad/s, tau_c = 10.53 s, K = 0 rad/s/sqrt(s) (rms log misfit 0.219).
# Read off the curve: N = 8.752e-05 rad/s sqrt(s) (68 % CI 8.691e-05 - 8.814e-05)
# Read off the curve: B = 4.614e-05 rad/s (68 % CI 4.241e-05 - 5.106e-05)
# A static log cannot show a turn-on bias, scale factor or range: add them from the datasheet.
type: gyro
description: identified from gyro_mems_static.csv
rate_hz: 99.99999999994884
arw_rad_per_sqrt_s: 8.736e-05
bias_instability_rad_s: 4.854e-05
bias_instability_tau_s: [6.31, 63.1]
resolution_rad_s: 0.0001332
