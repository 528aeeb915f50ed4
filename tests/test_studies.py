"""Studies: validation before running, plans and seeds, statistics, the store, resume, reports."""
from __future__ import annotations

import csv
import math
import sqlite3

import numpy as np
import pytest

from study_helpers import NOISY, PLUGINS, InProcessRunner, comparable, write_study
from wmr_sense.cli import main as cli_main
from wmr_sense.errors import ConfigError
from wmr_sense.studies import Runner, Store, StoreError, load_study, run_study, study_points, study_trials
from wmr_sense.studies.plan import sample_unit
from wmr_sense.studies.report import write_report
from wmr_sense.studies.stats import summarize
from wmr_sense.studies.validate import validate_study


class NoRunner(Runner):
    def results(self, tasks):
        raise AssertionError("a trial ran although the study is invalid")


class RecordingRunner(InProcessRunner):
    """Records when the study starts and stops it."""

    def __init__(self):
        super().__init__()
        self.events = []

    def start(self):
        self.events.append("start")

    def stop(self):
        self.events.append("stop")

    def results(self, tasks):
        self.events.append("results")
        yield from super().results(tasks)


# ---------------------------------------------------------------------------- validation
@pytest.mark.parametrize("fields, field, words", [
    ({"grid": {"controler.K_x": [1.0]}}, "grid.controler.K_x[0]", "controler"),
    ({"grid": {"controller.K_x": [1.0, -2.0]}}, "grid.controller.K_x[1]", "greater than 0"),
    ({"grid": {"sensors.encoders.lines_per_rev": [500, 0.5]}}, "grid.sensors.encoders.lines_per_rev[1]", "integer"),
    ({"grid": {"sensors.sonar.sigma_m": [0.01]}}, "grid.sensors.sonar.sigma_m[0]", "sonar"),
    ({"overrides": {"duration_s": -1}}, "overrides", "duration_s"),
    ({"metrics": ["position_rmse_m", "no_such_metric"]}, "metrics[1]", "no_such_metric"),
    ({"metrics": ["final_pose"]}, "metrics[0]", "single number"),
    ({"metrics": ["sensors.gyro.rejected"]}, "metrics[0]", "no sensor 'gyro'"),
    ({"sample": {"method": "lhs", "n": 3, "ranges": {"controller.K_x": {"low": 2.0, "high": 1.0}}}},
     "sample.ranges.controller.K_x", "greater than low"),
    ({"sample": {"method": "lhs", "n": 3, "ranges": {"controller.K_x": {"low": -1.0, "high": 1.0}}}},
     "sample.ranges.controller.K_x", "greater than 0"),
    ({"overrides": {**NOISY, "seed": 3}}, "", "seed"),
    ({"trials_per_point": 0}, "trials_per_point", "greater than or equal to 1"),
    ({"grid": {"controller.rate_hz": [20, 30]}}, "grid.controller.rate_hz[1]", "divide"),
    ({"plugins": ["no_such_module_xyz"]}, "plugins[0]", "cannot import"),
])
def test_invalid_studies_are_caught_before_any_trial(tmp_path, fields, field, words):
    path = write_study(tmp_path, **fields)
    with pytest.raises(ConfigError) as info:
        run_study(path, tmp_path / "out", NoRunner())
    err = info.value
    assert err.file == str(path)
    assert err.field == field, err.line()
    assert words in err.line()
    assert not (tmp_path / "out" / "study.sqlite").exists()


def test_the_runner_starts_before_validation_and_is_stopped_whatever_happens(tmp_path):
    bad = write_study(tmp_path, grid={"controler.K_x": [1.0]})
    runner = RecordingRunner()
    with pytest.raises(ConfigError):
        run_study(bad, tmp_path / "bad", runner)
    assert runner.events == ["start", "stop"]
    good = write_study(tmp_path, name="good", overrides=dict(NOISY, duration_s=0.2), trials_per_point=1)
    runner = RecordingRunner()
    run_study(good, tmp_path / "good", runner, report=False)
    assert runner.events == ["start", "results", "stop"] and runner.ran


def test_a_combination_that_fails_only_together_is_named(tmp_path):
    # a 40 Hz physics rate runs the 20 Hz controller, a 50 Hz controller runs at 100 Hz, not at 40 Hz.
    path = write_study(tmp_path, overrides={"duration_s": 0.4},
                       grid={"physics_rate_hz": [100, 40], "controller.rate_hz": [20, 50]}, metrics=["tracking_rms_m"])
    with pytest.raises(ConfigError) as info:
        validate_study(load_study(path))
    assert info.value.field == "grid"
    assert "physics_rate_hz=40" in info.value.message and "controller.rate_hz=50" in info.value.message


def test_a_scenario_that_cannot_run_is_caught_by_the_probe_run(tmp_path):
    path = write_study(tmp_path, plugins=[PLUGINS], overrides={**NOISY, "controller.type": "test_faulty_tracking"},
                       grid={"controller.fail_at_s": [0.0, 0.2]})
    with pytest.raises(ConfigError) as info:
        run_study(path, tmp_path / "out", NoRunner())
    assert info.value.field == "scenario"
    assert "3-tick trial run of point 0 failed" in info.value.message and "RuntimeError: test fault" in info.value.message


def test_cli_prints_file_and_field_and_exits_2(tmp_path, capsys):
    path = write_study(tmp_path, grid={"controller.K_x": [0.0]})
    assert cli_main(["study", str(path), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    line = capsys.readouterr().err.strip().splitlines()[-1]
    assert line.startswith(f"error: {path}:grid.controller.K_x[0]: ")


# ---------------------------------------------------------------------------- plans and seeds
def test_grid_is_the_full_product_and_seeds_are_stable(tmp_path):
    path = write_study(tmp_path, grid={"controller.K_x": [0.5, 1.0, 2.0], "reference.period_s": [40, 60]},
                       trials_per_point=3)
    study = load_study(path)
    points = study_points(study)
    assert [tuple(p.params.values()) for p in points] == [(a, b) for a in (0.5, 1.0, 2.0) for b in (40, 60)]
    trials = study_trials(study)
    assert len(trials) == 18 and len({t.key for t in trials}) == 18
    assert [t.seed for t in study_trials(load_study(path))] == [t.seed for t in trials]
    # common random numbers: replicate r has one seed at every point, distinct across replicates
    by_rep = {r: {t.seed for t in trials if t.replicate == r} for r in range(3)}
    assert all(len(s) == 1 for s in by_rep.values()) and len(set().union(*by_rep.values())) == 3
    # scaling adds replicates and keeps the existing ones
    scaled = {t.key: t.seed for t in study_trials(study, scale=2)}
    assert len(scaled) == 36 and all(scaled[t.key] == t.seed for t in trials)
    # another study seed gives other seeds
    other = load_study(write_study(tmp_path, name="other", seed=12, trials_per_point=3,
                                   grid={"controller.K_x": [0.5, 1.0, 2.0], "reference.period_s": [40, 60]}))
    assert not {t.seed for t in study_trials(other)} & {t.seed for t in trials}


def test_independent_seeding_gives_every_trial_its_own_seed(tmp_path):
    study = load_study(write_study(tmp_path, seeding="independent", trials_per_point=4,
                                   grid={"controller.K_x": [0.5, 1.0, 2.0]}))
    seeds = [t.seed for t in study_trials(study)]
    assert len(set(seeds)) == len(seeds) == 12
    assert all(0 <= s < 2**63 for s in seeds)


@pytest.mark.parametrize("method", ["lhs", "random"])
def test_sampling_fills_the_ranges(tmp_path, method):
    n = 12
    ranges = {"controller.K_x": {"low": 0.5, "high": 4.0}, "controller.K_phi": {"low": 0.1, "high": 10.0, "log": True}}
    study = load_study(write_study(tmp_path, grid={"reference.period_s": [40, 60]},
                                   sample={"method": method, "n": n, "ranges": ranges}))
    points = study_points(study)
    assert len(points) == 2 * n
    kx = np.array([p.params["controller.K_x"] for p in points[:n]])
    kphi = np.array([p.params["controller.K_phi"] for p in points[:n]])
    assert np.all((kx >= 0.5) & (kx < 4.0)) and np.all((kphi >= 0.1) & (kphi < 10.0))
    # the same samples at every grid cell
    assert [p.params["controller.K_x"] for p in points[n:]] == list(kx)
    if method == "lhs":   # one sample in each of the n equal strata (linear for K_x, logarithmic for K_phi)
        assert sorted(np.floor((kx - 0.5) / 3.5 * n).astype(int)) == list(range(n))
        assert sorted(np.floor(np.log(kphi / 0.1) / np.log(100.0) * n).astype(int)) == list(range(n))


def test_lhs_marginals_are_stratified_for_many_dimensions():
    u = sample_unit("lhs", 50, 4, seed=3)
    for j in range(4):
        assert sorted(np.floor(u[:, j] * 50).astype(int)) == list(range(50))
    assert np.array_equal(u, sample_unit("lhs", 50, 4, seed=3))
    assert not np.array_equal(u, sample_unit("lhs", 50, 4, seed=4))


# ---------------------------------------------------------------------------- statistics
def test_confidence_interval_matches_the_t_table():
    s = summarize([1.0, 2.0, 3.0, 4.0, None, float("nan")])
    assert s.n == 4 and s.mean == 2.5
    assert s.std == pytest.approx(math.sqrt(5 / 3))
    assert s.half_width == pytest.approx(3.182 * math.sqrt(5 / 3) / 2, rel=2e-4)   # t(0.975, 3) = 3.182
    one = summarize([7.0])
    assert one.n == 1 and one.mean == 7.0 and math.isnan(one.ci_low)


def test_confidence_interval_covers_the_mean_95_percent_of_the_time():
    rng = np.random.default_rng(5)
    cover = 0
    for _ in range(2000):
        s = summarize(list(rng.normal(3.0, 2.0, 5)))
        cover += s.ci_low <= 3.0 <= s.ci_high
    assert abs(cover / 2000 - 0.95) < 0.015      # binomial sd 0.005


# ---------------------------------------------------------------------------- running, resuming, reports
def test_run_resume_and_report(tmp_path, capsys):
    path = write_study(tmp_path)
    out = tmp_path / "out"
    first = InProcessRunner()
    res = run_study(path, out, first, report=False)
    assert (res.planned, res.skipped, res.ran, res.failed) == (4, 0, 4, 0)
    with Store.read(out / "study.sqlite") as store:
        rows = store.trials()
        meta = store.meta()
    assert len(rows) == 4 and {r["status"] for r in rows} == {"ok"}
    assert meta["study_hash"] == load_study(path).hash and meta["planned_trials"] == 4
    # different seeds give different noise; the same seed at the two slip levels differs too
    rmse = [r["metrics"]["position_rmse_m"] for r in rows]
    assert len(set(rmse)) == 4 and all(v > 0 for v in rmse)
    # resume: nothing to do
    again = InProcessRunner()
    res = run_study(path, out, again, report=False)
    assert again.ran == [] and res.skipped == 4
    # --scale 2 adds only the new replicates
    more = InProcessRunner()
    res = run_study(path, out, more, scale=2, progress=True)
    assert len(more.ran) == 4 and res.planned == 8
    bar = capsys.readouterr().err
    assert "8/8" in bar and ("trial/s" in bar or "s/trial" in bar)     # tqdm's bar with its rate and ETA
    with Store.read(out / "study.sqlite") as store:
        rows2 = store.trials()
    assert comparable(rows2).items() >= comparable(rows).items() and len(rows2) == 8
    # the CSV and report agree with statistics computed here from the stored metrics
    with open(out / "results.csv") as fh:
        table = list(csv.DictReader(fh))
    assert len(table) == 8 and {r["status"] for r in table} == {"ok"}
    p0 = [float(r["position_rmse_m"]) for r in table if r["point"] == "0"]
    assert p0 == [r["metrics"]["position_rmse_m"] for r in rows2 if r["point_index"] == 0]
    s = summarize(p0, method=None)          # the report's choice: bootstrap for a metric >= 0
    report = (out / "report.md").read_text()
    assert f"| 0 | 0.01 | 4 | {s.mean:.4g} | {s.std:.4g} | [{s.ci_low:.4g}, {s.ci_high:.4g}] |" in report
    assert (out / "plots" / "position_rmse_m_vs_sensors_encoders_slip_sigma_m_per_sqrt_m.png").stat().st_size > 1000
    import pyarrow.parquet as pq

    pt = pq.read_table(out / "results.parquet").to_pydict()
    assert pt["position_rmse_m"] == [float(r["position_rmse_m"]) for r in table]


def test_a_raising_trial_is_stored_and_the_report_marks_it(tmp_path):
    path = write_study(tmp_path, plugins=[PLUGINS], trials_per_point=2,
                       overrides={**NOISY, "controller.type": "test_faulty_tracking"},
                       grid={"controller.fail_at_s": [None, 0.2]})
    out = tmp_path / "out"
    res = run_study(path, out, InProcessRunner())
    assert (res.ran, res.failed) == (4, 2)
    with Store.read(out / "study.sqlite") as store:
        rows = store.trials()
    bad = [r for r in rows if r["status"] == "failed"]
    assert [r["point_index"] for r in bad] == [1, 1]
    assert all(r["error"].startswith("RuntimeError: test fault at t = 0.20 s") for r in bad)
    assert all(r["metrics"]["position_rmse_m"] is None for r in bad)
    report = (out / "report.md").read_text()
    assert "## Failed trials" in report and "**FAILED** (all 2 trials): RuntimeError: test fault" in report
    # failures are not retried unless asked
    runner = InProcessRunner()
    run_study(path, out, runner, report=False)
    assert runner.ran == []
    runner = InProcessRunner()
    run_study(path, out, runner, retry_failed=True, report=False)
    assert sorted(runner.ran) == sorted(r["key"] for r in bad)
    with Store.read(out / "study.sqlite") as store:
        attempts = {r["key"]: r["attempts"] for r in store.trials()}
    assert all(attempts[r["key"]] == 2 for r in bad) and sum(attempts.values()) == 6


def test_a_changed_study_is_refused_unless_new(tmp_path):
    path = write_study(tmp_path, grid={"controller.K_x": [1.0]}, trials_per_point=1)
    out = tmp_path / "out"
    run_study(path, out, InProcessRunner(), report=False)
    write_study(tmp_path, grid={"controller.K_x": [1.5]}, trials_per_point=1)
    with pytest.raises(StoreError, match="different version of this study.*--new"):
        run_study(path, out, NoRunner())
    runner = InProcessRunner()
    run_study(path, out, runner, new=True, report=False)
    assert len(runner.ran) == 1
    old = list(out.glob("study.sqlite.replaced-*"))
    assert len(old) == 1 and not old[0].name.endswith(("-wal", "-shm"))
    with Store.read(old[0]) as store:        # the old results are kept, still readable
        assert store.trials()[0]["params"] == {"controller.K_x": 1.0}
    with Store.read(out / "study.sqlite") as store:
        assert store.trials()[0]["params"] == {"controller.K_x": 1.5}


# ---------------------------------------------------------------------------- store failures
@pytest.fixture
def stored_study(tmp_path):
    path = write_study(tmp_path, trials_per_point=1)
    out = tmp_path / "out"
    run_study(path, out, InProcessRunner(), report=False)
    return path, out


def test_a_store_in_use_by_another_study_is_refused_and_stays_readable(stored_study):
    path, out = stored_study
    holder = Store.create_or_resume(out / "study.sqlite", load_study(path).hash, {})
    try:
        with pytest.raises(StoreError, match="in use by another running study"):
            run_study(path, out, NoRunner(), scale=2)
        assert cli_main(["study-report", str(out)]) == 0
    finally:
        holder.close()


def test_a_store_locked_by_a_foreign_writer_gives_a_clear_error(stored_study):
    path, out = stored_study
    foreign = sqlite3.connect(out / "study.sqlite", isolation_level=None)
    foreign.execute("BEGIN EXCLUSIVE")
    try:
        with pytest.raises(StoreError, match="locked by another process"):
            run_study(path, out, InProcessRunner(), scale=2)
    finally:
        foreign.execute("ROLLBACK")
        foreign.close()
    with Store.read(out / "study.sqlite") as store:
        assert len(store.trials()) == 2


def test_a_corrupt_store_gives_a_clear_error_and_is_left_untouched(stored_study, capsys):
    path, out = stored_study
    db = out / "study.sqlite"
    for suffix in ("-wal", "-shm"):
        (out / f"study.sqlite{suffix}").unlink(missing_ok=True)
    db.write_bytes(b"this is not an SQLite file" * 100)
    before = db.read_bytes()
    assert cli_main(["study", str(path), "--out", str(out), "--quiet"]) == 2
    assert "is not a readable study store" in capsys.readouterr().err
    assert db.read_bytes() == before
    assert cli_main(["study-report", str(out)]) == 2


def test_a_full_disk_stops_the_study_clearly_and_keeps_stored_trials(tmp_path, monkeypatch):
    path = write_study(tmp_path, trials_per_point=3)
    out = tmp_path / "out"
    real_insert = Store._insert
    calls = []

    def insert_until_full(self, row):
        calls.append(row[0])
        if len(calls) > 2:     # what SQLite raises when it cannot grow the file (SQLITE_FULL)
            raise sqlite3.OperationalError("database or disk is full")
        real_insert(self, row)

    monkeypatch.setattr(Store, "_insert", insert_until_full)
    runner = InProcessRunner()
    with pytest.raises(StoreError, match="disk holding .* is full.*the 2 trials stored before are safe"):
        run_study(path, out, runner)
    assert len(runner.ran) == 3          # stopped at the first failed write
    monkeypatch.setattr(Store, "_insert", real_insert)
    with Store.read(out / "study.sqlite") as store:
        assert [r["key"] for r in store.trials()] == calls[:2]
    resumed = InProcessRunner()
    run_study(path, out, resumed, report=False)
    assert len(resumed.ran) == 4


def test_a_real_sqlite_full_error_is_reported(stored_study):
    path, out = stored_study
    store = Store.create_or_resume(out / "study.sqlite", load_study(path).hash, {})
    try:
        pages = store.conn.execute("PRAGMA page_count").fetchone()[0]
        store.conn.execute(f"PRAGMA max_page_count={pages}")
        big = {"key": "x", "status": "ok", "metrics": {"m": 1.0}, "summary": {"blob": "z" * 200_000}}
        trial = study_trials(load_study(path), scale=5)[-1]
        with pytest.raises(StoreError, match="is full.*2 trials stored before are safe"):
            store.write_trial(trial, big)
    finally:
        store.close()
    with Store.read(out / "study.sqlite") as store:
        assert len(store.trials()) == 2
