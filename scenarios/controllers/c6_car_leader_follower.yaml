# C6 (book Sec 5.6.2): a car-like follower with the bicycle dynamics (3.64) keeps L_lf = 1 m
# straight behind (theta_lf = 180 deg) a leader whose motion is known: the leader's centre of
# gravity drives the reference (a circle of radius 3 m at 0.5 m/s).  The book gives no numbers:
# r = 0.1 m, b = d = 0.2 m (D = 2d as in the book), m = 10 kg, J = 1 kg m^2, steering servo T = 0.1 s,
# K = 1; K_x = 2, K1 = K2 = 10.  The follower starts at rest 0.6 m behind and 0.4 m beside its
# place in the formation (its place: G_f = (-1.4, -3), the leader at (0, -3) heading east).
name: c6_car_leader_follower
world: open_plane
robot: {model: car_bicycle_dynamic,
        geometry: {wheel_radius_m: 0.1, b_m: 0.2, d_m: 0.2, mass_kg: 10.0, inertia_kg_m2: 1.0,
                   steer_time_constant_s: 0.1, steer_gain: 1.0, max_steer_deg: 60.0},
        footprint: {shape: circle, radius_m: 0.3, height_m: 0.2}}
start_pose: [-2.0, -3.4, 0.0]
duration_s: 20
seed: 1
physics_rate_hz: 500
feedback: truth
estimator: {type: truth}
controller: {type: car_leader_follower, rate_hz: 100, L_d_m: 1.0, theta_d_deg: 180, K_x: 2.0, K1: 10.0, K2: 10.0}
reference: {type: circle, center: [0.0, 0.0], radius_m: 3.0, speed_m_s: 0.5, phase_deg: -90}
