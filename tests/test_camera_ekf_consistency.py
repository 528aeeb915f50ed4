"""Cameras in the loop over several seeds (slow): the EKF and the UKF fed by landmark blobs
detected in rendered omnidirectional and pinhole images, driving the Lyapunov tracker, are
consistent over 6 seeds (the time-mean of the 6-run average NEES inside the 6-run chi-square
band, the ANEES inside that band most of the time, ANIS/dim near 1), and the blob run agrees with
the analytic-bearing run of the same seed (same pixel-noise draws) to a fraction of the filter's
own standard deviation.  Seeds differ from the ones docs/estimators.md reports."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from wmr_sense.estimators.metrics import metrics_from_signals
from wmr_sense.sim.loop import run_loop
from wmr_sense.sim.scenario import load_scenario
from wmr_sense.studies.consistency import average_nees, average_nis

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parent.parent
SCENES = {"omni": ROOT / "scenarios" / "estimation_omni_camera.yaml",
          "front": ROOT / "scenarios" / "estimation_pinhole_camera.yaml"}
SEEDS = (31, 32, 33, 34, 35, 36)
DURATION_S = 12.0


def run(camera: str, seed: int, **changes):
    sc = load_scenario(SCENES[camera], {"duration_s": DURATION_S, "seed": seed, **changes})
    r = run_loop(sc)
    return r, metrics_from_signals(r.log.signals(), r.log.updates)


@pytest.mark.parametrize("camera", ["omni", "front"])
@pytest.mark.parametrize("kind", ["ekf", "ukf"])
def test_the_camera_fed_filter_is_consistent_over_seeds(camera, kind):
    series, frames, seen = [], 0, 0
    for seed in SEEDS:
        r, m = run(camera, seed, **{"estimator.type": kind})
        assert not m["divergence"]
        series.append(m["series"])
        shots = [x for x in r.log.measurements if x.sensor == camera]
        frames += len(shots)
        seen += sum(len(x.extra["visible"]) for x in shots)
    res = average_nees(series)
    lo, hi = res["band"]
    assert res["runs"] == len(SEEDS)
    assert lo <= res["anees_mean"] <= hi, res["anees_mean"]
    assert res["share_above_band"] <= 0.2, res           # at most mildly optimistic (seeds 11-16: 6-13 %)
    # the pinhole camera sees no landmark for ~40 % of the frames: the prediction carries those
    # stretches (its 30-seed verdict: tests/test_consistency_pinhole_camera.py)
    assert res["share_in_band"] >= (0.75 if camera == "omni" else 0.5), res["share_in_band"]
    nis = average_nis(series)[camera]
    assert 0.8 <= nis["anis_over_dim"] <= 1.25, nis
    assert seen / frames > (4.0 if camera == "omni" else 0.3)     # landmarks used per frame


@pytest.mark.parametrize("camera", ["omni", "front"])
def test_blob_run_agrees_with_the_analytic_run(camera):
    """Same seed, so the same pixel-noise draws: the two runs differ only by what the blob
    detector finds (centroid vs projected centre, small far landmarks not found, clipped blobs
    dropped).  The estimates stay within a fraction of the filter's position sigma."""
    rb, mb = run(camera, SEEDS[0])
    ra, ma = run(camera, SEEDS[0], **{f"sensors.{camera}.bearings.mode": "analytic"})
    sb, sa = rb.log.signals(), ra.log.signals()
    d = np.hypot(np.asarray(sb["est_x"]) - sa["est_x"], np.asarray(sb["est_y"]) - sa["est_y"])
    sigma = np.sqrt(np.asarray(sb["est_cov_xx"]) + np.asarray(sb["est_cov_yy"]))
    assert np.median(d / sigma) < 0.5
    assert np.max(d / sigma) < 2.0
    dphi = np.abs(np.asarray(sb["est_phi"]) - sa["est_phi"]) / np.sqrt(np.asarray(sb["est_cov_phiphi"]))
    assert np.median(dphi) < 0.5
    assert np.percentile(dphi, 95) < 1.5       # a landmark found in one run only moves its heading for a while
    for m in (mb, ma):
        assert m["position_rmse_m"] < 0.03
