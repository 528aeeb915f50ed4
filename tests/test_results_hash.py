"""Fixed-seed short runs of the shipped scenarios against stored hashes of their results.

Speed work must not change what a run computes: the signals, every measurement (time, sensor,
validity, unit, values), the update reports, the events and the summary's metrics are hashed
and compared, bit for bit, with ``tests/golden/results_hash.json``.  A change that alters
results on purpose regenerates the file with ``WMR_SENSE_UPDATE_HASHES=1 pytest
tests/test_results_hash.py`` and says why in its commit.
"""
from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
GOLDEN = ROOT / "tests" / "golden" / "results_hash.json"

# scenario -> simulated seconds: every sensor kind, every estimator family, the book's drives
CASES = {
    "scenarios/default.yaml": 6.0,
    "scenarios/range_sensors_office.yaml": 3.0,
    "scenarios/estimation_office.yaml": 4.0,
    "scenarios/estimation_campus.yaml": 4.0,
    "scenarios/outdoor_campus.yaml": 4.0,
    "scenarios/proprioceptive_office.yaml": 4.0,
    "scenarios/omni_office.yaml": 1.0,
    "scenarios/book/t4_polar_parking_ekf.yaml": 3.0,
    "scenarios/book/t8_omni_computed_torque_ekf.yaml": 3.0,
    "scenarios/book/t6_car_invariant_manifold_ekf.yaml": 3.0,
}

# provenance, not results: timings, and what depends on where the checkout lies (paths in the config hash)
VOLATILE = {"wall_time_s", "real_time_factor", "stage_time_s", "scenario_file", "package_version", "config_hash"}


def _feed(h, value) -> None:
    """Arrays by their exact bytes (numpy's repr rounds), everything else by repr."""
    if isinstance(value, np.ndarray) and value.dtype != object:
        h.update(str(value.dtype).encode() + str(value.shape).encode())
        h.update(np.ascontiguousarray(value).tobytes())
    else:
        h.update(repr(value).encode())


def result_digest(scenario: str, duration: float) -> str:
    from wmr_sense.sim.loop import run_loop
    from wmr_sense.sim.run import summarize
    from wmr_sense.sim.scenario import load_scenario

    sc = load_scenario(ROOT / scenario, {"duration_s": duration})
    result = run_loop(sc)
    h = hashlib.sha256()
    for name, column in result.log.signals().items():
        h.update(name.encode())
        _feed(h, column)
    for m in result.log.measurements:
        h.update(f"{m.sensor}|{m.time_s!r}|{bool(m.valid)}|{m.unit}".encode())
        _feed(h, np.atleast_1d(np.asarray(m.value, dtype=float)))
    for t, rep in result.log.updates:
        h.update(repr(t).encode())
        for key, value in sorted(vars(rep).items()):
            h.update(key.encode())
            _feed(h, value if not isinstance(value, (int, float, str, bool, type(None))) else repr(value))
    summary = summarize(sc, result)
    kept = {k: v for k, v in summary.items() if k not in VOLATILE}
    h.update(json.dumps(kept, sort_keys=True, default=repr).encode())
    return h.hexdigest()


@pytest.mark.parametrize("scenario", sorted(CASES))
def test_results_match_the_stored_hash(scenario):
    digest = result_digest(scenario, CASES[scenario])
    stored = json.loads(GOLDEN.read_text()) if GOLDEN.is_file() else {}
    if os.environ.get("WMR_SENSE_UPDATE_HASHES") == "1":
        stored[scenario] = digest
        GOLDEN.write_text(json.dumps(dict(sorted(stored.items())), indent=2) + "\n")
        pytest.skip("hash stored")
    assert scenario in stored, f"no stored hash for {scenario}: run with WMR_SENSE_UPDATE_HASHES=1"
    assert digest == stored[scenario], f"{scenario}: results differ from the stored run"
