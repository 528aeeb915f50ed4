"""Reports from a store filled with known trial values: the tables agree with statistics
computed independently (Python's ``statistics``), failed points are marked, every plot exists."""
from __future__ import annotations

import csv
import itertools
import math
import statistics

import pytest

from study_helpers import write_study
from wmr_sense.studies import Store, load_study, study_trials
from wmr_sense.studies.report import write_report

def exact_bootstrap_ci(values, level=0.95):
    """The percentile interval of the mean over all n^n resamples (equally likely), with
    linear interpolation between order statistics - computed here without numpy."""
    means = sorted(statistics.fmean(r) for r in itertools.product(values, repeat=len(values)))

    def q(p):
        h = (len(means) - 1) * p
        lo = math.floor(h)
        return means[lo] + (h - lo) * (means[min(lo + 1, len(means) - 1)] - means[lo])

    return q(0.5 - level / 2), q(0.5 + level / 2)


def fill_store(folder, study_path, value, fail=lambda t: False):
    study = load_study(study_path)
    out = folder / "out"
    meta = {"study_name": study.spec.name, "study_file": study.file, "study_spec": study.spec.model_dump(mode="json")}
    trials = study_trials(study)
    with Store.create_or_resume(out / "study.sqlite", study.hash, meta) as store:
        store.set_meta("planned_trials", len(trials) + 1)
        for t in trials:
            if fail(t):
                res = {"status": "failed", "metrics": {m: None for m in study.spec.metrics}, "summary": None,
                       "error": "RuntimeError: boom\nTraceback ...", "wall_time_s": 0.1, "started_at": 0.0,
                       "finished_at": 0.1, "worker": "w:1"}
            else:
                res = {"status": "ok", "metrics": {m: value(t, m) for m in study.spec.metrics}, "summary": {},
                       "error": None, "wall_time_s": 0.1, "started_at": 0.0, "finished_at": 0.1, "worker": "w:1"}
            store.write_trial(t, res)
    return out, trials


def test_two_way_grid_report_tables_and_heatmap(tmp_path):
    path = write_study(tmp_path, trials_per_point=3, grid={"reference.period_s": [40, 60], "controller.K_x": [0.5, 2.0]},
                       metrics=["tracking_rms_m", "completed"])      # columns in file order, not sorted

    def value(t, m):
        kx, per = t.point.params["controller.K_x"], t.point.params["reference.period_s"]
        return kx * 10 + per / 10 + t.replicate ** 2 if m == "tracking_rms_m" else 1.0

    def fail(t):   # point (2.0, 60): all trials fail; point (0.5, 60): one of three
        p = t.point.params
        return p["reference.period_s"] == 60 and (p["controller.K_x"] == 2.0 or t.replicate == 1)

    out, trials = fill_store(tmp_path, path, value, fail)
    info = write_report(out)
    assert {k: info[k] for k in ("trials", "failed", "points", "plots")} == \
        {"trials": 12, "failed": 4, "points": 4, "plots": 3}           # "completed" is 1 everywhere: no plot
    report = (out / "report.md").read_text()
    assert "| point | `reference.period_s` | `controller.K_x` | n |" in report
    for t in trials[::3]:
        reps = [value(u, "tracking_rms_m") for u in trials if u.point == t.point and not fail(u)]
        kx, per = t.point.params["controller.K_x"], t.point.params["reference.period_s"]
        row_start = f"| {t.point.index} | {per:g} | {kx:g} | {len(reps)} | "
        line = next(ln for ln in report.splitlines() if ln.startswith(row_start))
        if not reps:
            assert "| — | — | — | **FAILED** (all 3 trials): RuntimeError: boom |" in line
            continue
        mean, sd = statistics.mean(reps), statistics.stdev(reps)
        cells = [c.strip() for c in line.split("|")[1:-1]]
        assert float(cells[4]) == pytest.approx(mean, rel=1e-3)
        assert float(cells[5]) == pytest.approx(sd, rel=1e-3)
        lo, hi = (float(x) for x in cells[6].strip("[]").split(","))
        want_lo, want_hi = exact_bootstrap_ci(reps)                    # a metric >= 0: the bootstrap interval
        assert cells[7] == "bootstrap" and min(reps) <= lo <= mean <= hi <= max(reps)
        assert lo == pytest.approx(want_lo, rel=2e-3) and hi == pytest.approx(want_hi, rel=2e-3)
        if len(reps) == 2:
            assert cells[8] == "**1 of 3 trials failed**: RuntimeError: boom"
    assert "Trials stored: 12 of 13 planned (8 finished, 4 failed). **The study is incomplete**" in report
    assert report.count("RuntimeError: boom |") >= 4          # the failed-trials table lists each one
    for name in ("tracking_rms_m_vs_controller_K_x", "tracking_rms_m_vs_reference_period_s", "tracking_rms_m_heatmap"):
        assert (out / "plots" / f"{name}.png").stat().st_size > 1000
        assert f"(plots/{name}.png)" in report
    assert not (out / "plots" / "completed_heatmap.png").exists() and "Every finished trial gave 1: no plot." in report
    with open(out / "results.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["status"] for r in rows].count("failed") == 4
    assert all(r["tracking_rms_m"] == "" for r in rows if r["status"] == "failed")


def test_labelled_mapping_axis_and_sampled_axis_report(tmp_path):
    ctrl = [{"type": "lyapunov_tracking", "K_x": 1.0}, {"type": "lyapunov_tracking_general"}]
    path = write_study(tmp_path, trials_per_point=2,
                       grid={"controller": {"values": ctrl, "labels": ["C1", "general"]}},
                       sample={"method": "lhs", "n": 3, "ranges": {"reference.period_s": {"low": 30, "high": 90}}},
                       metrics=["tracking_rms_m"])
    out, trials = fill_store(tmp_path, path, lambda t, m: t.point.params["reference.period_s"] / 100 + t.replicate)
    info = write_report(out)
    assert info["points"] == 6 and info["plots"] == 2          # vs controller, vs period; no heat map
    report = (out / "report.md").read_text()
    assert "| C1 |" in report and "| general |" in report and "3 Latin-hypercube points" in report
    assert (out / "plots" / "tracking_rms_m_vs_controller.png").stat().st_size > 1000
    assert (out / "plots" / "tracking_rms_m_vs_reference_period_s.png").stat().st_size > 1000
    import pyarrow.parquet as pq

    table = pq.read_table(out / "results.parquet").to_pydict()
    assert table["controller"][0].startswith("{") and len(table["reference.period_s"]) == 12


def test_a_full_disk_while_reporting_keeps_the_old_report_and_the_store(tmp_path, monkeypatch):
    import errno
    from pathlib import Path

    from wmr_sense.errors import WmrSenseError

    path = write_study(tmp_path, trials_per_point=1, grid={}, metrics=["tracking_rms_m"])
    out, _ = fill_store(tmp_path, path, lambda t, m: 0.5)
    write_report(out)
    before = (out / "report.md").read_text()
    real = Path.write_bytes

    def full(self, data):
        if self.name.startswith(".report.md"):
            real(self, data[: len(data) // 2])           # a partial temporary file, then ENOSPC
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(self, data)

    monkeypatch.setattr(Path, "write_bytes", full)
    with pytest.raises(WmrSenseError, match="disk is full: could not write .*report.md; the study store is unaffected"):
        write_report(out)
    assert (out / "report.md").read_text() == before
    assert not list(out.glob(".report.md.tmp-*"))
    with Store.read(out / "study.sqlite") as store:
        assert len(store.trials()) == 1
