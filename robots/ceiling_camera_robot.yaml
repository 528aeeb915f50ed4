# The differential drive of book Example 9.7 / Table 13.5: r = 0.1 m, a = 0.5 m, m = 10 kg,
# I = 5 kg m^2, the dynamics (9.147a) D v' = E tau + d with E = (1/r)[[1, 1], [2a, -2a]] (the
# book's yaw factor) and the disturbance d1, d2 uniform in [-1, 1] (N, N m), drawn every 10 ms.
model: diff_drive_dynamic_disturbed
geometry:
  wheel_radius_m: 0.1
  half_track_m: 0.5
  mass_kg: 10.0
  inertia_kg_m2: 5.0
  yaw_gain: book
  disturbance: {bound: [1.0, 1.0], hold_s: 0.01, seed: 1}
footprint: {shape: circle, radius_m: 0.55, height_m: 0.3}
