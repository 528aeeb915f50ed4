# Gyro identified from gyro_fog_static.csv by wmr-sense noise-id (overlapping Allan deviation).
# Fit of white + bias instability + random walk: N = 3.482e-06 rad/sqrt(s), B = 2.524e-07 rad/s flat from 251.2 s to 3981 s, K = 0 rad/s/sqrt(s) (rms log misfit 0.0302).  <- this file
# Fit of white + Gauss-Markov + random walk: N = 3.488e-06 rad/sqrt(s), GM sigma = 3.226e-07 rad/s, tau_c = 401.5 s, K = 0 rad/s/sqrt(s) (rms log misfit 0.238).
# Read off the curve: N = 3.492e-06 rad/s sqrt(s) (68 % CI 3.486e-06 - 3.499e-06)
# Read off the curve: B = 2.508e-07 rad/s (68 % CI 2.231e-07 - 2.923e-07)
# A static log cannot show a turn-on bias, scale factor or range: add them from the datasheet.
type: gyro
description: identified from gyro_fog_static.csv
rate_hz: 1.0
arw_rad_per_sqrt_s: 3.482e-06
bias_instability_rad_s: 2.524e-07
bias_instability_tau_s: [251.2, 3981.0]
