# Incremental quadrature wheel encoders, Pioneer-3DX-like: 500-line optical disks decoded x4
# (2000 counts per wheel revolution), sampled at 50 Hz.  Ideal geometry (e_d = 1); a little slip
# (2 mm per sqrt(m) of wheel travel) and slip bursts on floors with friction below 0.3.
type: wheel_encoders
description: 500-line quadrature encoders (x4 = 2000 counts/rev), light slip
rate_hz: 50
lines_per_rev: 500
quadrature: 4
diameter_ratio: 1.0
slip_sigma_m_per_sqrt_m: 0.002
burst_friction_below: 0.3
burst_rate_per_m: 0.5
burst_sigma_rad: 0.5
