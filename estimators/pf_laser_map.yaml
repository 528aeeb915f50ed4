# Particle-filter map matching (book Sec 12.6.4, 12.8.4): the laser scan against the office mesh
# by a likelihood field, from a uniform prior over the free floor (global localization).
type: pf
prediction: {source: encoders, sensor: encoders}
updates: [laser]
particles: 2000
initial_particles: 20000
resampling: systematic
ess_fraction: 0.5
prior: {type: uniform, clearance_m: 0.2}
injection: {alpha_slow: 0.001, alpha_fast: 0.1}
range_likelihood: {model: likelihood_field, sigma_hit_m: 0.2, z_hit: 0.9, max_beams: 30, field_resolution_m: 0.05}
process_noise:
  slip_sigma_m_per_sqrt_m: 0.03
  lateral_sigma_m_per_sqrt_m: 0.01
  turn_sigma_rad_per_sqrt_rad: 0.05
  drift_sigma_rad_per_sqrt_m: 0.02
