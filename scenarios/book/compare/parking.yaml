# Parking laws for `wmr-sense compare scenarios/book/t4_polar_parking_odometry.yaml
# --controllers scenarios/book/compare/parking.yaml`: the same start, goal and odometry, each law
# truth-fed and estimate-fed.
polar_C4: {type: polar_parking, rate_hz: 100, K1: 3.0, K2: 6.0, q2: 1.0}
invariant_manifold_C13: {type: invariant_manifold, rate_hz: 100, k1: 2.0, k2: 5.0}
