"""The default estimator is consistent over Monte-Carlo runs, not one seed: 30 seeds x 20 s of the
default scenario (its EKF sensors only: the range sensors do not feed this estimator and each
component has its own noise stream), the average NEES against the 30-run chi-square band."""
from __future__ import annotations

import numpy as np
import pytest

from wmr_sense.config import PROJECT_ROOT
from wmr_sense.estimators.metrics import metrics_from_signals
from wmr_sense.studies.consistency import point_consistency

SENSORS = {
    "encoders": {"spec": "sensors/encoders_pioneer.yaml"},
    "gyro": {"spec": "sensors/gyro_mems.yaml", "mount": {"xyz": [0, 0, 0.2]}},
    "compass": {"spec": "sensors/compass_digital.yaml", "mount": {"xyz": [0.1, 0, 0.25]}},
    "beacons": {"spec": "sensors/beacon_ultrasonic.yaml", "mount": {"xyz": [0, 0, 0.3]}},
}


@pytest.mark.slow
@pytest.mark.parametrize("first_seed, min_share", [(1000, 0.9), (3000, 0.75)])
def test_default_ekf_is_consistent_over_30_seeds(first_seed, min_share):
    """Seeds 1000-1029: the set the process noise was checked on (its along-track slip noise is
    the encoders' own, 0.002 m per sqrt(m)); measured ANEES mean 2.83, inside the band 94 % of
    the time, above it 1 %.  Seeds 3000-3029, held out: 3.11, 80 % inside, 15 % above (the
    gyro's turn-on bias and scale-factor error, which the 3-state filter does not model, make
    a few runs optimistic in the first turn).  The share of time inside a 30-run band varies
    this much between seed sets; the mean and the NIS are steadier."""
    from wmr_sense.sim.loop import run_loop
    from wmr_sense.sim.scenario import load_scenario

    trials = []
    for seed in range(first_seed, first_seed + 30):
        sc = load_scenario(PROJECT_ROOT / "scenarios" / "default.yaml",
                           {"duration_s": 20, "seed": seed, "sensors": SENSORS})
        res = run_loop(sc)
        m = metrics_from_signals(res.log.signals(), res.log.updates)
        trials.append({"point_index": 0, "status": "ok", "summary": {"estimation": {"series": m["series"]}}})
    r = point_consistency(trials)
    nees = r["nees"]
    assert nees["runs"] == 30 and nees["band"] == pytest.approx((2.19, 3.94), abs=0.005)
    assert 2.6 < nees["anees_mean"] < 3.4
    assert nees["share_in_band"] >= min_share and nees["share_above_band"] <= 0.2
    assert 0.8 < r["nis"]["compass"]["anis_over_dim"] < 1.25           # the compass R matches its noise
    assert 0.8 < r["nis"]["beacons"]["anis_over_dim"] < 1.25
