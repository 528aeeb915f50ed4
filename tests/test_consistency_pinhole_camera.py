"""The pinhole-camera-fed filters are consistent over Monte-Carlo runs (slow): 30 seeds x 20 s of
scenarios/estimation_pinhole_camera.yaml, the 30-run average NEES against the chi-square band of
30 runs x 3 dof, [2.19, 3.94] (Bar-Shalom's ANEES test, wmr_sense.studies.consistency).

The scenario's prediction assumes the encoders' own slip wheel by wheel and reports the belief at
the time asked.  First the base: the prediction alone (no camera) is consistent.  Then the EKF and
the UKF with the camera's bearings; the analytic variant (the landmark centres projected, the same
0.5 px pixel noise) stands for the blob detector, which adds about 2 % to the pixel variance
(tests/test_camera_ekf_consistency.py compares the two)."""
from __future__ import annotations

import pytest

from wmr_sense.config import PROJECT_ROOT
from wmr_sense.estimators.metrics import metrics_from_signals
from wmr_sense.studies.consistency import point_consistency

pytestmark = pytest.mark.slow

SCENARIO = PROJECT_ROOT / "scenarios" / "estimation_pinhole_camera.yaml"
SEEDS = range(300, 330)


def consistency(**changes) -> dict:
    from wmr_sense.sim.loop import run_loop
    from wmr_sense.sim.scenario import load_scenario

    trials = []
    for seed in SEEDS:
        sc = load_scenario(SCENARIO, {"duration_s": 20, "seed": seed, **changes})
        res = run_loop(sc)
        m = metrics_from_signals(res.log.signals(), res.log.updates)
        assert not m["divergence"]
        trials.append({"point_index": 0, "status": "ok", "summary": {"estimation": {"series": m["series"]}}})
    r = point_consistency(trials)
    assert r["nees"]["runs"] == 30 and r["nees"]["band"] == pytest.approx((2.19, 3.94), abs=0.005)
    return r


def test_the_prediction_alone_is_consistent():
    """Encoders only: the wheel-by-wheel slip grows the covariance as the error grows.  Measured:
    ANEES mean 2.58, inside the band 80 % of the time, never above (below on 4-10 s).  Seeds
    200-229: 2.98, 99 % inside; there the additive slip and turn terms it replaces, with the belief
    at the last reading and a 2 mm / 0.1 deg initial sigma, gave 2.28, 40 % inside, 56 % below."""
    r = consistency(**{"sensors": {"encoders": {"spec": "sensors/encoders_pioneer.yaml"}}, "estimator.updates": []})
    nees = r["nees"]
    lo, hi = nees["band"]
    assert lo < nees["anees_mean"] < hi
    assert nees["share_in_band"] >= 0.75 and nees["share_above_band"] <= 0.02


@pytest.mark.parametrize("kind", ["ekf", "ukf"])
def test_the_camera_fed_filter_is_consistent_over_30_seeds(kind):
    """Measured: EKF ANEES mean 2.71, 93 % inside, 0 % above; UKF 2.73, 92 %, 0.5 % above;
    ANIS/dim 0.95-0.96."""
    r = consistency(**{"estimator.type": kind, "sensors.front.overrides.bearings.mode": "analytic"})
    nees = r["nees"]
    lo, hi = nees["band"]
    assert lo < nees["anees_mean"] < hi
    assert nees["share_in_band"] >= 0.9 and nees["share_above_band"] <= 0.05
    assert 0.9 < r["nis"]["front"]["anis_over_dim"] < 1.1                # the camera's R matches its noise
