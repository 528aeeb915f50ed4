"""Trilateration and triangulation (book Sec 12.6.2-12.6.3) against closed forms, finite differences,
translation invariance, a Monte-Carlo covariance and the book's iteration x_{q+1} = x_q - A^+ F."""
import math

import numpy as np
import pytest

from wmr_sense.errors import NumericalError
from wmr_sense.estimators.trilateration import (bearing_fix_covariance, bearing_jacobian, bearing_residuals,
                                                circle_intersections, initial_pose_from_bearings,
                                                initial_pose_from_ranges, range_fix_covariance,
                                                triangulate_gauss_newton, trilaterate_cluster,
                                                trilaterate_gauss_newton, trilaterate_linear)

BEACONS = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]])
TRUTH = np.array([3.0, 4.0])
TRI_B = np.array([[0.0, 0.0], [10.0, 0.0], [5.0, 9.0]])
TRI_POSE = np.array([4.0, 3.0, 0.7])


def ranges(beacons, p):
    return np.linalg.norm(np.asarray(beacons, float)[:, :2] - np.asarray(p, float)[:2], axis=1)


def bearings(beacons, pose):
    b = np.asarray(beacons, float)
    return np.arctan2(b[:, 1] - pose[1], b[:, 0] - pose[0]) - pose[2]


def fd(f, x, eps=1e-6):
    x = np.asarray(x, float)
    return np.stack([(np.asarray(f(x + d)) - np.asarray(f(x - d))) / (2 * eps) for d in np.eye(x.size) * eps], axis=1)


# ----------------------------------------------------------------------------- circles
def test_circle_intersections_closed_forms():
    # the two points of circles about (0,0) r 5 and (6,0) r 5 are (3, +-4): mirror images, both returned
    p = circle_intersections([0, 0], 5.0, [6, 0], 5.0)
    np.testing.assert_allclose(sorted(p.tolist()), [[3.0, -4.0], [3.0, 4.0]], atol=1e-12)
    # centres 1 m apart: unit circles meet at (0.5, +-sqrt(3)/2)
    p = circle_intersections([0, 0], 1.0, [1, 0], 1.0)
    np.testing.assert_allclose(sorted(p.tolist()), [[0.5, -math.sqrt(3) / 2], [0.5, math.sqrt(3) / 2]], atol=1e-12)
    # internal tangency (|r1 - r2| = distance of the centres): the one point (3, 0)
    np.testing.assert_allclose(circle_intersections([0, 0], 3.0, [2, 0], 1.0), [[3.0, 0.0]], atol=1e-12)
    # a beacon's height (a third coordinate) is ignored, as by every solver here
    np.testing.assert_allclose(circle_intersections([0, 0, 2.5], 5.0, [6, 0, -1.0], 5.0),
                               circle_intersections([0, 0], 5.0, [6, 0], 5.0))
    # none: concentric, apart, nested; always a (k, 2) array
    for args in (([0, 0], 1.0, [0, 0], 1.0), ([0, 0], 1.0, [5, 0], 1.0), ([0, 0], 5.0, [1, 0], 1.0)):
        assert circle_intersections(*args).shape == (0, 2)


# ----------------------------------------------------------------------------- range fixes
def test_linear_and_gauss_newton_fixes_move_with_the_beacons():
    """Translation invariance: beacons and robot shifted together give the shifted fix (the
    linear solution's |x_1|^2 - |x_j|^2 terms vanish only when beacon 1 is at the origin)."""
    shift = np.array([5.0, -3.0])
    b, truth = BEACONS + shift, TRUTH + shift
    r = ranges(b, truth)
    np.testing.assert_allclose(trilaterate_linear(b, r), truth, atol=1e-9)
    np.testing.assert_allclose(trilaterate_gauss_newton(b, r, truth + [2.0, -1.0])[0], truth, atol=1e-9)
    np.testing.assert_allclose(trilaterate_cluster(b, r), truth, atol=1e-9)


def test_gauss_newton_counts_its_iterations_and_takes_the_book_step():
    r = ranges(BEACONS, TRUTH)
    x, q = trilaterate_gauss_newton(BEACONS, r, TRUTH)            # already there: one zero step
    np.testing.assert_allclose(x, TRUTH, atol=1e-12)
    assert q == 1
    x0 = np.array([1.0, 1.5])
    A = 2.0 * (x0 - BEACONS)                                       # L13583-13605
    F = np.sum((x0 - BEACONS) ** 2, axis=1) - r ** 2
    one = x0 - np.linalg.pinv(A) @ F
    x1, q1 = trilaterate_gauss_newton(BEACONS, r, x0, max_iter=1)
    np.testing.assert_allclose(x1, one, atol=1e-12)
    assert q1 == 1
    two = one - np.linalg.pinv(2.0 * (one - BEACONS)) @ (np.sum((one - BEACONS) ** 2, axis=1) - r ** 2)
    np.testing.assert_allclose(trilaterate_gauss_newton(BEACONS, r, x0, max_iter=2)[0], two, atol=1e-12)
    # a pose (x, y, phi) as the start: the heading is ignored
    np.testing.assert_allclose(trilaterate_gauss_newton(BEACONS, r, [*x0, 2.0], max_iter=1)[0], one, atol=1e-12)


def test_range_solver_errors_say_what_is_wrong():
    with pytest.raises(NumericalError, match="at least 3"):
        trilaterate_linear([[0, 0], [1, 0]], [1, 1])
    with pytest.raises(NumericalError, match="collinear"):
        trilaterate_linear([[0, 0], [1, 0], [2, 0]], [1, 1, 1])
    with pytest.raises(NumericalError, match="diverged"), np.errstate(all="ignore"):
        # three beacons on one point, a start 1e-300 m away: the step 1 / (2e-300) overflows
        trilaterate_gauss_newton([[0, 0]] * 3, [1.0, 1.0, 1.0], [1e-300, 0.0])
    with pytest.raises(NumericalError, match="fewer than two"):
        trilaterate_cluster([[0, 0], [5, 0], [0, 5]], [1.0, 1.0, 1.0])       # no two circles meet


def test_cluster_starts_from_the_closest_pair_not_the_first_point():
    """Truth (3, -4): the first circle pair's first point (3, 4) is the ghost; noise-free, the
    cluster must still be exactly the truth."""
    truth = np.array([3.0, -4.0])
    r = ranges(BEACONS, truth)
    assert np.allclose(circle_intersections(BEACONS[0], r[0], BEACONS[1], r[1])[0], [3.0, 4.0])
    np.testing.assert_allclose(trilaterate_cluster(BEACONS, r), truth, atol=1e-9)


def test_cluster_of_noisy_ranges_is_the_mean_of_the_near_truth_intersections():
    """With small noise the cluster holds, for each pair of circles, the intersection nearer the
    truth (the N = 3 distinct points of the procedure, L13607-13615), and returns their mean."""
    rng = np.random.default_rng(4)
    for _ in range(5):
        r = ranges(BEACONS, TRUTH) + 0.05 * rng.normal(size=3)
        near = []
        for i, j in ((0, 1), (0, 2), (1, 2)):
            p = circle_intersections(BEACONS[i], r[i], BEACONS[j], r[j])
            near.append(p[np.argmin(np.linalg.norm(p - TRUTH, axis=1))])
        np.testing.assert_allclose(trilaterate_cluster(BEACONS, r), np.mean(near, axis=0), atol=1e-12)


def test_cluster_of_two_beacons_is_the_chord_midpoint():
    """Two beacons, two intersections: the N = 2 cluster is both points, their mean the foot
    c1 + a e on the centre line, a = (r1^2 - r2^2 + d^2) / 2d."""
    b = np.array([[0.0, 0.0], [8.0, 0.0]])
    r = np.array([5.0, 5.0])
    np.testing.assert_allclose(trilaterate_cluster(b, r), [4.0, 0.0], atol=1e-12)


def test_range_fix_covariance_and_initialiser():
    """A pose (x, y, phi) as the position: the heading is ignored.  Two beacons at right angles
    seen from the robot give the diagonal sigma^2 I."""
    b = np.array([[10.0, 0.0], [0.0, 10.0], [-10.0, 0.0]])
    np.testing.assert_allclose(range_fix_covariance(b, [0.0, 0.0, 1.3], 0.2),
                               range_fix_covariance(b, [0.0, 0.0], 0.2))
    np.testing.assert_allclose(range_fix_covariance(b[:2], [0.0, 0.0], 0.2), 0.04 * np.eye(2), atol=1e-15)
    r = ranges(BEACONS, TRUTH)
    pose, P = initial_pose_from_ranges(BEACONS, r, 0.1)
    assert pose.tolist() == pytest.approx([3.0, 4.0, 0.0]) and P.shape == (3, 3)
    assert np.all(P[2, :2] == 0.0) and P[2, 2] == pytest.approx(math.pi ** 2)
    pose, P = initial_pose_from_ranges(BEACONS, r, 0.1, heading=0.4, heading_sigma_rad=0.2)
    assert pose[2] == 0.4 and P[2, 2] == pytest.approx(0.04)
    np.testing.assert_allclose(P[:2, :2], range_fix_covariance(BEACONS, TRUTH, 0.1), atol=1e-12)


# ----------------------------------------------------------------------------- bearing fixes
def test_bearing_jacobian_matches_finite_differences():
    for pose in (TRI_POSE, np.array([-2.0, 7.5, -2.9]), np.array([6.0, 1.0, 3.1])):
        np.testing.assert_allclose(bearing_jacobian(pose, TRI_B),
                                   fd(lambda p: bearing_residuals(p, TRI_B, np.zeros(3)), pose), atol=1e-8)


def test_triangulation_counts_its_iterations_and_takes_a_gauss_newton_step():
    theta = bearings(TRI_B, TRI_POSE)
    p, q = triangulate_gauss_newton(TRI_B, theta, TRI_POSE)
    np.testing.assert_allclose(p, TRI_POSE, atol=1e-12)
    assert q == 1
    x0 = TRI_POSE + [0.3, -0.2, 0.05]
    res = bearing_residuals(x0, TRI_B, theta)
    step = np.linalg.lstsq(fd(lambda p: bearing_residuals(p, TRI_B, theta), x0), -res, rcond=None)[0]
    assert np.sum(bearing_residuals(x0 + step, TRI_B, theta) ** 2) < np.sum(res ** 2)   # the full step is taken
    p1, q1 = triangulate_gauss_newton(TRI_B, theta, x0, max_iter=1)
    np.testing.assert_allclose(p1, x0 + step, atol=1e-7)
    assert q1 == 1
    p2, _ = triangulate_gauss_newton(TRI_B, theta, x0, max_iter=2)
    assert np.linalg.norm(p2 - TRI_POSE) < 0.1 * np.linalg.norm(p1 - TRI_POSE)            # a second step
    # a longer state (x, y, phi, ...) as the start: only the pose is used
    np.testing.assert_allclose(triangulate_gauss_newton(TRI_B, theta, [*x0, 9.0], max_iter=1)[0], p1)
    with pytest.raises(NumericalError, match="at least 3"):
        triangulate_gauss_newton(TRI_B[:2], theta[:2], x0)


def undamped_newton(b, theta, x0, n=100):
    """The book's Newton-Raphson without the step halving (L13633-13639)."""
    p = np.array(x0, float)
    for _ in range(n):
        p = p + np.linalg.lstsq(bearing_jacobian(p, b), -bearing_residuals(p, b, theta), rcond=None)[0]
        p[2] = (p[2] + math.pi) % (2 * math.pi) - math.pi
    return p


@pytest.mark.parametrize("x0", [[3.4, 7.6, -0.3], [7.5, 8.2, 0.1], [2.2, 7.2, -0.75], [-3.5, -0.1, 1.65],
                                [9.5, 7.4, -0.4], [5.1, 9.9, -1.3], [6.7, 11.0, 1.4]])
def test_step_halving_converges_where_the_undamped_newton_does_not(x0):
    theta = bearings(TRI_B, TRI_POSE)
    assert not np.allclose(undamped_newton(TRI_B, theta, x0), TRI_POSE, atol=1e-6)
    np.testing.assert_allclose(triangulate_gauss_newton(TRI_B, theta, x0)[0], TRI_POSE, atol=1e-9)


def test_bearing_initialiser_falls_back_to_the_beacon_centroid():
    """From this guess Gauss-Newton runs into a wrong minimum; the start at the beacons' centroid
    (60, 30) reaches the truth, and the initialiser keeps the better fit of the two."""
    b = np.array([[20.0, 0.0], [120.0, 0.0], [70.0, 90.0]])
    pose = np.array([60.0, 30.0, 0.7])
    theta, x0 = bearings(b, pose), [52.0, 86.0, 1.3]
    assert not np.allclose(triangulate_gauss_newton(b, theta, x0)[0], pose, atol=1e-3)
    fit, P = initial_pose_from_bearings(b, theta, 0.01, x0)
    np.testing.assert_allclose(fit, pose, atol=1e-9)
    np.testing.assert_allclose(initial_pose_from_bearings(b, theta, 0.01, [*x0, 5.0])[0], pose, atol=1e-9)
    np.testing.assert_allclose(P, bearing_fix_covariance(b, pose, 0.01), rtol=1e-6)


def test_bearing_fix_covariance_is_the_spread_of_noisy_fixes():
    """Monte Carlo: triangulating bearings with N(0, sigma^2) noise scatters the pose with the
    covariance (J^T J)^-1 sigma^2 (to first order), and it scales with sigma^2."""
    rng = np.random.default_rng(7)
    b = np.array([[0.0, 0.0], [10.0, 0.0], [5.0, 9.0], [-1.0, 8.0]])
    sigma = math.radians(0.5)
    theta = bearings(b, TRI_POSE)
    fits = np.array([triangulate_gauss_newton(b, theta + sigma * rng.normal(size=4), TRI_POSE)[0] for _ in range(400)])
    C = bearing_fix_covariance(b, TRI_POSE, sigma)
    emp = np.cov(fits.T)
    np.testing.assert_allclose(np.sqrt(np.diag(emp)), np.sqrt(np.diag(C)), rtol=0.15)
    np.testing.assert_allclose(bearing_fix_covariance(b, TRI_POSE, 2 * sigma), 4 * C, rtol=1e-12)
