"""Shared pieces of the study tests: small study files and an in-process runner."""
from __future__ import annotations

from pathlib import Path

import yaml

from wmr_sense.studies import Runner
from wmr_sense.studies.trial import TIMING_FIELDS, run_trial

HERE = Path(__file__).resolve().parent
BASE_SCENARIO = str(HERE / "study_scenario.yaml")
PLUGINS = str(HERE / "study_plugins.py")

# Dead reckoning from slipping encoders: the metrics depend on the seed.
NOISY = {"duration_s": 0.4, "sensors.encoders": {"spec": "sensors/encoders_pioneer.yaml"},
         "estimator": {"type": "odometry", "encoders": "encoders"}}


def write_study(folder: Path, name: str = "study", **fields) -> Path:
    data = {"name": name, "scenario": BASE_SCENARIO, "seed": 11, "trials_per_point": 2,
            "overrides": dict(NOISY),
            "grid": {"sensors.encoders.slip_sigma_m_per_sqrt_m": [0.01, 0.05]},
            "metrics": ["position_rmse_m", "tracking_rms_m"]}
    data.update(fields)
    path = Path(folder) / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


class InProcessRunner(Runner):
    """Runs trials one after the other in this process (test helper; counts the calls)."""

    def __init__(self):
        self.ran = []

    def describe(self) -> str:
        return "in-process"

    def results(self, tasks):
        for t in tasks:
            self.ran.append(t.key)
            yield run_trial(t)


def comparable(rows) -> dict:
    """Stored trials without machine-dependent fields, keyed by trial key."""
    out = {}
    for r in rows:
        summary = r["summary"]
        assert summary is None or not set(TIMING_FIELDS) & set(summary)
        out[r["key"]] = (r["point_index"], r["params"], r["replicate"], r["seed"], r["status"],
                         r["metrics"], summary, (r["error"] or "").split("\n", 1)[0])
    return out
