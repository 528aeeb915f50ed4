# T6 (Sec 6.4.3): the car chained-form invariant-manifold law C16 (6.101, corrected s4) with
# k1 = 2, k2 = 0, k3 = 4 and the poles (-2, -3), i.e. g = (-30, -84).  The book's example is pure
# algebra; this run parks the rear-drive car from (-2, 0.2, 0) at the origin.
name: t6_car_invariant_manifold
world: calibration
robot: robots/car.yaml
start_pose: [-2.0, 0.2, 0.0]
duration_s: 8
seed: 1
physics_rate_hz: 200
feedback: estimate
estimator: {type: truth}
controller: {type: car_invariant_manifold, rate_hz: 200, k1: 2.0, k2: 0.0, k3: 4.0, poles: [-2.0, -3.0]}
reference: {type: goal, pose: [0.0, 0.0, 0.0]}
