"""Trilateration and triangulation against exact synthetic geometry (estimation.md Sec 4.2-4.3)."""
import numpy as np
import pytest

from wmr_sense.errors import NumericalError
from wmr_sense.estimators.trilateration import (circle_intersections, initial_pose_from_bearings,
                                                initial_pose_from_ranges, range_fix_covariance,
                                                triangulate_gauss_newton, trilaterate_cluster,
                                                trilaterate_gauss_newton, trilaterate_linear)

BEACONS = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]])
RANGES = np.array([5.0, np.sqrt(65.0), np.sqrt(45.0)])   # truth (3, 4)


def test_three_methods_recover_3_4_noise_free():
    np.testing.assert_allclose(trilaterate_linear(BEACONS, RANGES), [3, 4], atol=1e-9)
    xy, it = trilaterate_gauss_newton(BEACONS, RANGES, [1.0, 1.0])
    np.testing.assert_allclose(xy, [3, 4], atol=1e-9)
    assert it < 20
    np.testing.assert_allclose(trilaterate_cluster(BEACONS, RANGES), [3, 4], atol=1e-9)


def test_circle_intersections_geometry():
    p = circle_intersections([0, 0], 5.0, [10, 0], np.sqrt(65.0))
    assert len(p) == 2
    for q in p:
        assert np.hypot(*q) == pytest.approx(5.0) and np.hypot(q[0] - 10, q[1]) == pytest.approx(np.sqrt(65))
    assert len(circle_intersections([0, 0], 1.0, [5, 0], 1.0)) == 0          # too far apart
    assert len(circle_intersections([0, 0], 5.0, [1, 0], 1.0)) == 0          # one inside the other
    assert len(circle_intersections([0, 0], 1.0, [2, 0], 1.0)) == 1          # tangent


def test_noisy_ranges_all_methods_near_truth_and_gn_beats_linear_on_average():
    rng = np.random.default_rng(0)
    b = np.array([[0, 0], [20, 0], [0, 20], [20, 20], [10, -5]], float)
    truth = np.array([7.0, 9.0])
    err_lin, err_gn, err_cl = [], [], []
    for _ in range(200):
        r = np.linalg.norm(b - truth, axis=1) + 0.1 * rng.normal(size=len(b))
        err_lin.append(np.linalg.norm(trilaterate_linear(b, r) - truth))
        err_gn.append(np.linalg.norm(trilaterate_gauss_newton(b, r, [1, 1])[0] - truth))
        err_cl.append(np.linalg.norm(trilaterate_cluster(b, r) - truth))
    assert max(err_gn) < 0.5 and max(err_cl) < 1.0 and max(err_lin) < 1.0
    # Gauss-Newton is the ML estimate for Gaussian range noise; its RMS error matches the CRLB
    crlb = np.sqrt(np.trace(range_fix_covariance(b, truth, 0.1)))
    assert np.sqrt(np.mean(np.square(err_gn))) == pytest.approx(crlb, rel=0.2)
    assert np.mean(err_gn) <= np.mean(err_lin) + 1e-9


def test_triangulation_recovers_pose():
    b = np.array([[0, 0], [10, 0], [5, 9]], float)
    pose = np.array([4.0, 3.0, 0.7])
    theta = np.arctan2(b[:, 1] - pose[1], b[:, 0] - pose[0]) - pose[2]
    est, _ = triangulate_gauss_newton(b, theta, [5.0, 4.0, 0.0])
    np.testing.assert_allclose(est, pose, atol=1e-9)
    p0, P = initial_pose_from_bearings(b, theta + 0.0, np.radians(1.0), [5, 4, 0])
    np.testing.assert_allclose(p0, pose, atol=1e-9)
    assert np.all(np.linalg.eigvalsh(P) > 0)


def test_initial_pose_from_ranges_and_degenerate_inputs():
    pose, P = initial_pose_from_ranges(BEACONS, RANGES, 0.1)
    np.testing.assert_allclose(pose[:2], [3, 4], atol=1e-9)
    assert P[2, 2] == pytest.approx(np.pi ** 2) and np.all(np.linalg.eigvalsh(P[:2, :2]) > 0)
    with pytest.raises(NumericalError):
        trilaterate_linear([[0, 0], [1, 0], [2, 0]], [1, 1, 1])
    with pytest.raises(NumericalError):
        trilaterate_linear([[0, 0], [1, 0]], [1, 1])


@pytest.mark.parametrize("kind", ["ranges", "bearings"])
def test_filter_initialised_from_a_beacon_fix(kind):
    """initialize_from: a wrong prior is replaced by the trilaterated / triangulated pose."""
    from wmr_sense.estimators.base import make_estimator
    from wmr_sense.sensors.base import Measurement, Observation
    from wmr_sense.sensors.beacons import BeaconBearingModel, BeaconRangeModel
    from wmr_sense.belief import Belief

    beacons = np.array([[0.0, 0.0, 2.5], [10.0, 0.0, 2.5], [0.0, 10.0, 2.5], [10.0, 10.0, 2.5]])
    cls = BeaconRangeModel if kind == "ranges" else BeaconBearingModel
    model = cls(beacons, np.array([0.1, 0.05]), 0.3, 0.2, 1e-6)

    class Beacons:
        def observe(self, m, world):
            return Observation([(np.asarray(m.value, dtype=float), model)])

    truth = np.array([3.0, 4.0, 0.5])
    z = model.h(truth)
    z[1] = np.nan                                                   # one beacon out of sight
    est = make_estimator({"type": "ekf", "updates": ["b"], "initialize_from": "b", "initial_sigma_phi_deg": 1.0},
                         None, {"b": Beacons()}, None, Belief(0.0, np.array([8.0, 1.0, 0.5])), "<t>")
    est.update(Measurement("b", 0.0, z, True, "m"))
    b = est.belief(0.0)
    np.testing.assert_allclose(b.state, truth, atol=1e-4)
    assert np.sqrt(b.cov[0, 0]) < 0.01
