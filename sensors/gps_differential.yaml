# Differential GPS: about 1 m (book Sec 4.7, L3660).  UERE: 0.3 m white + 0.7 m Gauss-Markov
# (tau 60 s) -> 2-D RMS ~ 1 m at HDOP 1.2.  1 Hz, 0.1 s latency, 10 deg mask.
type: gps
description: differential GPS, ~1 m
rate_hz: 1
latency_s: 0.1
elevation_mask_deg: 10
uere_sigma_m: 0.3
uere_gm_sigma_m: 0.7
uere_gm_tau_s: 60
velocity_sigma_m_s: 0.05
