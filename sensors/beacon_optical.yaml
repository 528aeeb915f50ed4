# Optical bearing head (book Sec 12.6.3): a rotating sensor measuring beacon angles relative to
# the robot's axis, 0.3 deg (5.2 mrad) noise, 60 m reach, 5 Hz, beacon identities known.
type: beacon_bearing
description: rotating optical bearing head, 0.3 deg
rate_hz: 5
max_range_m: 60
identities: known
noise:
- {type: white, sigma: 0.0052}
