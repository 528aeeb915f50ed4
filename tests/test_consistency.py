"""Monte-Carlo consistency (ANEES / ANIS over the trials of a study point) against independent
truths: the chi-square quantiles of scipy, draws from the exact chi-square distribution, and a
matched linear Kalman filter whose NEES is chi-square(3) by construction."""
from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from wmr_sense.estimators.kalman import LinearKalmanFilter
from wmr_sense.estimators.metrics import consistency_metrics
from wmr_sense.estimators.base import UpdateReport
from wmr_sense.studies.consistency import average_nees, average_nis, point_consistency, report_section


def _series(nees, dt=0.05):
    return {"time_s": (dt * np.arange(len(nees))).tolist(), "nees": list(map(float, nees)), "nis": {}}


def test_band_is_the_n_run_chi_square_band():
    rng = np.random.default_rng(0)
    res = average_nees([_series(rng.chisquare(3, 10)) for _ in range(30)])
    assert res["band"] == pytest.approx(tuple(stats.chi2.ppf([0.025, 0.975], 90) / 30))
    assert res["band"] == pytest.approx((2.19, 3.94), abs=0.005)          # the 30-run band


def test_exact_chi_square_runs_are_consistent_and_inflated_ones_are_not():
    rng = np.random.default_rng(1)
    runs = [rng.chisquare(3, 400) for _ in range(30)]
    ok = average_nees([_series(r) for r in runs])
    assert 0.92 <= ok["share_in_band"] <= 0.98 and ok["consistent"]          # ~95 % inside by construction
    bad = average_nees([_series(2.0 * r) for r in runs])                      # an optimistic filter
    assert bad["share_above_band"] > 0.9 and not bad["consistent"]
    low = average_nees([_series(0.5 * r) for r in runs])                      # a pessimistic one
    assert low["share_below_band"] > 0.9 and not low["consistent"]


def test_a_matched_kalman_filter_is_consistent_over_monte_carlo_runs():
    """x' = x + w, z = x + v in 3 dimensions: the KF is the optimal filter, its NEES chi2(3)."""
    Q, R = 0.01 * np.eye(3), 0.04 * np.eye(3)
    series = []
    for seed in range(30):
        rng = np.random.default_rng(100 + seed)
        kf = LinearKalmanFilter(np.zeros(3), 0.1 * np.eye(3))
        x = rng.normal(size=3) * np.sqrt(0.1)
        t, est, truth, covs = [], [], [], []
        for k in range(120):
            x = x + rng.normal(size=3) * 0.1
            kf.predict(np.eye(3), Q)
            kf.update(x + rng.normal(size=3) * 0.2, np.eye(3), R)
            t.append(0.1 * k), est.append(kf.x.copy()), truth.append(x.copy()), covs.append(kf.P.copy())
        truth, est = np.array(truth), np.array(est)
        truth[:, 2], est[:, 2] = truth[:, 2] * 1e-3, est[:, 2] * 1e-3        # keep the "heading" far from wrapping
        covs = np.array(covs)
        covs[:, 2, :] *= 1e-3
        covs[:, :, 2] *= 1e-3
        series.append(consistency_metrics(t, truth, est, covs)["series"])
    res = average_nees(series)
    assert res["consistent"] and res["share_in_band"] >= 0.9
    assert res["anees_mean"] == pytest.approx(3.0, abs=0.15)


def test_average_nis_band_sums_the_dimensions():
    rng = np.random.default_rng(2)
    series = []
    for _ in range(20):
        rows = [[0.2 * k, float(rng.chisquare(2 + k % 2)), 2 + k % 2] for k in range(100)]
        series.append({"time_s": [0.0], "nees": [3.0], "nis": {"b": rows}})
    r = average_nis(series)["b"]
    assert r["anis_over_dim"] == pytest.approx(1.0, abs=0.05)
    assert r["high"][1] == pytest.approx(stats.chi2.ppf(0.975, 20 * 3) / 20)   # odd times: dimension 3
    assert 0.88 <= r["share_in_band"] <= 1.0


def test_series_come_from_the_run_metrics_and_reach_the_report(tmp_path):
    rng = np.random.default_rng(3)
    trials = []
    for rep in range(10):
        n = 60
        t = 0.1 * np.arange(n)
        truth = np.zeros((n, 3))
        covs = np.repeat(np.diag([0.01, 0.01, 0.001])[None], n, axis=0)
        est = rng.normal(size=(n, 3)) * np.sqrt([0.01, 0.01, 0.001])
        upd = [(0.1 * k, UpdateReport("compass", np.zeros(1), float(rng.chisquare(1)), True, 1)) for k in range(n)]
        series = consistency_metrics(t, truth, est, covs, upd)["series"]
        trials.append({"point_index": 0, "status": "ok", "summary": {"estimation": {"series": series}}})
    res = point_consistency(trials)
    assert res["nees"]["runs"] == 10 and set(res["nis"]) == {"compass"}
    md, files = report_section(tmp_path, trials, [{"point": 0, "params": {}}], "toy")
    assert "## Monte-Carlo consistency" in md and "| 0 | 10 |" in md
    assert files and files[0].is_file() and files[0].stat().st_size > 10_000


def test_slip_detection_adds_the_one_wheel_slip_variance():
    """d = dphi_odometry - dphi_gyro above k sigma of its no-slip spread: var(dx) += (a d)^2."""
    from wmr_sense.estimators.motion import OdometryNoise
    noise = OdometryNoise(turn_sigma_rad_per_sqrt_rad=0.02, drift_sigma_rad_per_sqrt_m=0.005, slip_detection_sigma=3.0)
    inc = np.array([0.02, 0.0, 0.001])                  # gyro heading increment in inc[2]
    gyro_var = 1e-8
    agree, slip = 0.001 + 1e-5, 0.021                   # 3 sigma of the no-slip spread is 0.009 rad at 0.021
    spread = 0.02 ** 2 * slip + 0.005 ** 2 * 0.02 + gyro_var
    assert (slip - 0.001) ** 2 > 9 * spread
    assert noise.slip_variance(agree, inc, gyro_var, 0.19) == 0.0
    assert noise.slip_variance(slip, inc, gyro_var, 0.19) == pytest.approx((0.19 * (slip - 0.001)) ** 2)


def test_gyro_scale_term_is_a_random_walk_in_the_angle_turned():
    """var(dphi) += sigma_s^2 |dphi| per gyro increment: over a turn of Phi the summed variance is
    sigma_s^2 |Phi|, which equals the variance s^2 Phi^2 of a constant scale error s ~ N(0,
    sigma_s^2) at Phi = 1 rad (Monte-Carlo over drawn scale errors); without the term the
    variance is the old rate variance plus the bias floor exactly."""
    from wmr_sense.estimators.motion import OdometryNoise
    plain = OdometryNoise(gyro_sigma_rad_per_sqrt_s=0.005)
    scaled = OdometryNoise(gyro_sigma_rad_per_sqrt_s=0.005, gyro_scale_sigma_rad_per_sqrt_rad=0.01)
    rate_var, dt = 7.7e-7 * 0.01 ** 2, 0.01
    assert plain.gyro_increment_var(rate_var, 0.3, dt) == rate_var + 0.005 ** 2 * dt
    steps = np.full(100, 0.01)                                  # 1 rad turned in 100 increments
    added = sum(scaled.gyro_increment_var(0.0, d, dt) - plain.gyro_increment_var(0.0, d, dt) for d in steps)
    assert added == pytest.approx(0.01 ** 2 * 1.0, rel=1e-12)
    s = np.random.default_rng(5).normal(0.0, 0.01, 200_000)   # drawn scale errors
    assert np.var(s * steps.sum()) == pytest.approx(added, rel=0.02)
