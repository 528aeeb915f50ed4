# The same encoders with Borenstein's typical systematic error: right wheel 0.2 % larger
# (e_d = d_R/d_L = 1.002) and no random slip, for UMBmark-style calibration studies.
type: wheel_encoders
description: 500-line x4 encoders, e_d = 1.002, no slip (UMBmark calibration)
rate_hz: 50
lines_per_rev: 500
quadrature: 4
diameter_ratio: 1.002
