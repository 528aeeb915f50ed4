"""Row-wise gating of a range scan (``gate: rows``): beams that disagree with the map at the
current estimate (behind an obstacle edge, a glass pane) are dropped one by one instead of vetoing
the scan; the update of the kept beams equals the whole-scan update of the same beams."""
from __future__ import annotations

import numpy as np

from range_helpers import ROOT, calibration
from wmr_sense.config import load_yaml
from wmr_sense.estimators.base import make_estimator
from wmr_sense.sensors.base import Measurement, MountSpec
from wmr_sense.sensors.loader import sensor_from_dict
from wmr_sense.belief import Belief

TRUTH = np.array([0.3, 0.2, 0.4])


def _setup(gate):
    data = dict(load_yaml(ROOT / "sensors" / "laser_sick_lms200.yaml"), fov_deg=360.0, mixed_pixels=False)
    laser = sensor_from_dict("laser", data, "laser", "", MountSpec(xyz=(0.1, 0.0, 2.2)))
    world = calibration()
    entry = {"sensor": "laser", "gate": gate} if gate else "laser"
    est = make_estimator({"type": "ekf", "updates": [entry], "initial_sigma_xy_m": 0.02, "initial_sigma_phi_deg": 1.0,
                          "initial_offset": [0.01, -0.01, 0.5]}, None, {"laser": laser}, world,
                         Belief(0.0, TRUTH.copy()), "<t>")
    return laser, world, est


def test_a_few_bad_beams_no_longer_veto_the_scan():
    laser, world, est = _setup("rows")
    model = laser.measurement_model(world)
    rng = np.random.default_rng(0)
    z = model.h(TRUTH) + rng.normal(size=model.dim) * np.sqrt(np.diag(model.R(TRUTH)))
    bad = rng.choice(model.dim, 12, replace=False)
    z[bad] += 1.5                                           # beams that see past an edge
    m = Measurement("laser", 0.0, z, True, "m", {"beam_valid": np.ones(model.dim, bool)})
    prior = est.belief(0.0).state.copy()
    rep = est.update(m)
    assert rep.accepted and model.dim - 12 - 5 <= rep.dim <= model.dim - 12
    counts = est.gate.counts()["laser"]
    assert counts["rejected"] >= 12 and counts["accepted"] == rep.dim
    after = est.belief(0.0).state
    assert np.linalg.norm((after - TRUTH)[:2]) < 0.3 * np.linalg.norm((prior - TRUTH)[:2])

    _, _, whole = _setup("reading")                          # the whole-scan gate refuses it
    assert not whole.update(m).accepted

    # a second method: pick the rows by hand (nu_i^2 / S_ii <= chi2_1(0.99) = 6.635 at the prior)
    # and apply them in one ungated whole-scan update: the same estimate
    _, _, ref = _setup("reading")
    ref.gate.probability = None
    inn = ref.core.innovation(z, model)
    keep = inn.nu ** 2 / inn.row_variances() <= 6.634896601021214
    assert keep.sum() == rep.dim and not keep[bad].any()
    zz = z.copy()
    zz[~keep] = np.nan
    assert ref.update(Measurement("laser", 0.0, zz, True, "m")).accepted
    np.testing.assert_allclose(ref.belief(0.0).state, after, atol=1e-9)
    np.testing.assert_allclose(ref.belief(0.0).cov, est.belief(0.0).cov, atol=1e-12)
