# Digital (fluxgate / magnetoresistive) compass module with 1 deg resolution (book Sec 4.6.2),
# 0.5 deg noise, a small calibrated-out residue of hard iron and the world's declination applied.
type: compass
description: 1 deg digital compass
rate_hz: 10
resolution_deg: 1.0
noise_sigma_deg: 0.5
hard_iron_uT: [0.3, -0.2]
