# Standalone (pseudorange) GPS: about 15 m (book Sec 4.7, L3660).  UERE: 3 m white + 12 m
# Gauss-Markov (tau 300 s) -> 2-D RMS ~ 15 m at HDOP 1.2.  1 Hz, 0.1 s latency, 10 deg mask.
type: gps
description: standalone GPS, ~15 m
rate_hz: 1
latency_s: 0.1
elevation_mask_deg: 10
uere_sigma_m: 3.0
uere_gm_sigma_m: 12.0
uere_gm_tau_s: 300
velocity_sigma_m_s: 0.1
