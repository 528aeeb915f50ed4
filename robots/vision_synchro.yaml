# Stand-in for the synchro-drive of book 9.9.3 (Okamoto and Grassi): a holonomic base (the book
# layout of a three-wheel omnidirectional drive, (2.73)) commanded with omega = 0, so that the
# chassis keeps its heading and translates in any direction like a synchro-drive; a mast carries
# the omnidirectional camera (the body is 0.3 m tall).
model: omni3
geometry: {wheel_radius_m: 0.05, wheel_distance_m: 0.18, layout: book}
footprint: {shape: circle, radius_m: 0.2, height_m: 0.3}
limits: {wheel_speed_rad_s: 20, wheel_accel_rad_s2: 40}
