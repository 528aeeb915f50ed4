# Analog compass module that distinguishes only eight directions (book Sec 4.6.2, L3585):
# 45 deg bins, no declination correction (it reports magnetic, not true, heading).
type: compass
description: 8-direction analog compass (45 deg bins)
rate_hz: 5
resolution_deg: 45
noise_sigma_deg: 2.0
declination_correction_deg: 0.0
