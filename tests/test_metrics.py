"""Consistency metrics: a consistent filter is inside the chi-square band; an overconfident one is not."""
import numpy as np
import pytest
from scipy.stats import chi2

from estimation_helpers import toy_run
from wmr_sense.estimators.kalman import LinearKalmanFilter
from wmr_sense.estimators.metrics import (chi2_band, consistency_metrics, divergence_events, metrics_from_signals,
                                          nees, nis_by_sensor)


def _synthetic_run(r_factor: float, seed: int = 2, steps: int = 2000):
    """A 3-state random walk observed directly; the filter uses R * r_factor."""
    rng = np.random.default_rng(seed)
    Q, R = np.diag([0.01, 0.01, 0.001]), np.diag([0.25, 0.25, 0.01])
    kf = LinearKalmanFilter(np.zeros(3), np.eye(3))
    x = rng.normal(size=3)
    T, X, E, P = [], [], [], []
    for k in range(steps):
        x = x + rng.normal(size=3) * np.sqrt(np.diag(Q))
        kf.predict(np.eye(3), Q)
        kf.update(x + rng.normal(size=3) * np.sqrt(np.diag(R)), np.eye(3), R * r_factor)
        T.append(0.1 * k); X.append(x.copy()); E.append(kf.x.copy()); P.append(kf.P.copy())
    return np.array(T), np.array(X), np.array(E), np.array(P)


def test_band_values():
    lo, hi = chi2_band(3)
    assert lo == pytest.approx(0.2158, abs=1e-4) and hi == pytest.approx(9.3484, abs=1e-4)
    lo10, hi10 = chi2_band(3, runs=10)       # the mean of 10 runs: chi2(30)/10
    assert lo10 == pytest.approx(chi2.ppf(0.025, 30) / 10) and hi10 == pytest.approx(chi2.ppf(0.975, 30) / 10)


def test_consistent_synthetic_filter_is_inside_the_band():
    m = consistency_metrics(*_synthetic_run(1.0))
    assert m["consistent"] and 0.9 <= m["nees_share_in_band"] <= 0.99
    assert m["nees_mean"] == pytest.approx(3.0, abs=0.4)
    assert m["inside_2sigma_share"] == pytest.approx(chi2.cdf(4.0, 2), abs=0.05)   # 86.5 %
    assert not m["divergence"]


def test_r_ten_times_too_small_is_flagged_inconsistent():
    m = consistency_metrics(*_synthetic_run(0.1))
    assert not m["consistent"] and m["nees_mean"] > 9.35 and m["nees_share_above_band"] > 0.3
    assert m["inside_2sigma_share"] < 0.6


def test_localizer_with_r_ten_times_too_small_is_flagged():
    good = consistency_metrics(*toy_run(None, seed=21, steps=800)[:4])
    bad = consistency_metrics(*toy_run(None, seed=21, steps=800, r_scale=0.1)[:4])
    assert good["consistent"] and not bad["consistent"]
    assert bad["nees_mean"] > 2 * good["nees_mean"]


def test_nees_of_known_values_and_nan_cov():
    e = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    P = np.array([np.eye(3), np.full((3, 3), np.nan)])
    v = nees(e, P)
    assert v[0] == 1.0 and np.isnan(v[1])


def test_divergence_needs_a_sustained_excess_or_a_nonfinite_covariance():
    t = np.arange(100) * 0.1
    P = np.repeat(np.eye(3)[None], 100, axis=0)
    v = np.ones(100); v[10:30] = 100.0           # 1.9 s above
    assert divergence_events(t, v, P, 21.0, 5.0) == []
    v[10:80] = 100.0                              # 6.9 s above
    ev = divergence_events(t, v, P, 21.0, 5.0)
    assert len(ev) == 1 and ev[0]["time_s"] == pytest.approx(1.0) and ev[0]["kind"] == "divergence"
    P[50, 0, 0] = np.nan
    ev = divergence_events(t, np.ones(100), P, 21.0, 5.0)
    assert ev[0]["message"] == "non-finite covariance" and ev[0]["time_s"] == pytest.approx(5.0)


def test_nis_per_sensor_and_signals_adapter():
    from wmr_sense.estimators.base import UpdateReport
    reps = [(0.0, UpdateReport("gps", np.zeros(2), 1.0, True, 2)), (1.0, UpdateReport("gps", np.zeros(2), 80.0, False, 2)),
            (1.0, UpdateReport("compass", np.zeros(1), 0.5, True, 1))]
    nis = nis_by_sensor(reps)
    assert nis["gps"]["updates"] == 2 and nis["gps"]["rejected"] == 1 and nis["gps"]["share_in_band"] == 0.5
    assert nis["compass"]["mean_nis"] == 0.5
    T, X, E, P = _synthetic_run(1.0, steps=300)
    sig = {"time_s": T}
    for i, c in enumerate(("x", "y", "phi")):
        sig[f"true_{c}"], sig[f"est_{c}"], sig[f"est_var_{c}"] = X[:, i], E[:, i], P[:, i, i]
    m = metrics_from_signals(sig, reps)
    assert m["covariance_logged"] == "diagonal" and m["nis"]["gps"]["updates"] == 2
    assert m["position_rmse_m"] == pytest.approx(np.sqrt(np.mean(np.sum((E - X)[:, :2] ** 2, axis=1))))


def test_convergence_time_and_distance():
    from wmr_sense.estimators.metrics import convergence
    t = np.arange(10.0)
    truth = np.column_stack([t, np.zeros(10), np.zeros(10)])          # 1 m per step
    err = np.zeros((10, 3)); err[:4, 0] = 1.0; err[2, 0] = 0.1       # settles after sample 3
    c = convergence(t, truth, err, 0.3)
    assert c["after_s"] == 4.0 and c["after_m"] == 4.0
    err[-1, 0] = 1.0
    assert convergence(t, truth, err, 0.3)["after_s"] is None


def test_estimation_summary_merges_filter_events_and_gate_counts():
    from wmr_sense.estimators.metrics import estimation_summary
    T, X, E, P, reports, est = toy_run(None, seed=3, steps=200)
    sig = {"time_s": T}
    for i, c in enumerate(("x", "y", "phi")):
        sig[f"true_{c}"], sig[f"est_{c}"], sig[f"est_var_{c}"] = X[:, i], E[:, i], P[:, i, i]
    est.events.append({"time_s": 1.0, "kind": "divergence", "message": "test"})
    s = estimation_summary(est, sig, reports)
    assert s["divergence"][0]["message"] == "test" and not s["consistent"]
    assert s["gate"]["gps"]["accepted"] == 20
    full = {k: v for k, v in sig.items() if not k.startswith("est_var")}
    for n, (i, j) in zip(("xx", "xy", "xphi", "yy", "yphi", "phiphi"), [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]):
        full[f"est_cov_{n}"] = P[:, i, j]
    s_full = estimation_summary(est, full, reports)
    assert s_full["covariance_logged"] == "full" and s_full["nees_mean"] is not None
    truth_like = type("T", (), {"uses_truth": True})()
    assert estimation_summary(truth_like, sig, reports) == {}
