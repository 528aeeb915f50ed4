"""Run a study: check its folder (new, empty or its own earlier one: :mod:`wmr_sense.outputs`),
validate it, open (or resume) its store, run the missing trials on a runner, store each as it
finishes, then write the report."""
from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

from ..errors import ConfigError
from ..outputs import check_study_folder, make_study_folder
from .plan import Trial, study_trials, trial_overrides
from .report import write_report
from .spec import Study, load_study
from .store import Store
from .trial import TrialTask
from .validate import validate_study

STORE_NAME = "study.sqlite"
MAX_SCALE = 10_000


@dataclass
class StudyOutcome:
    planned: int
    skipped: int          # already stored before this run
    ran: int
    failed: int           # failed in this run
    store: Path


def trial_task(study: Study, trial: Trial) -> TrialTask:
    return TrialTask(trial.key, str(study.scenario_path), trial_overrides(study, trial),
                     tuple(study.spec.metrics), study.plugin_refs, study.spec.unread_sensors == "simulate")


def pending_trials(trials: list[Trial], statuses: dict, retry_failed: bool) -> list[Trial]:
    """Trials not stored yet, and (with ``retry_failed``) the stored failures."""
    return [t for t in trials if statuses.get(t.key) is None or (retry_failed and statuses[t.key] == "failed")]


def run_study(study_file: str | Path, out_dir: str | Path, runner, retry_failed: bool = False,
              new: bool = False, scale: int = 1, progress: Optional[bool] = None,
              report: bool = True, fmt: str = "png", phases=None) -> StudyOutcome:
    """Run (or resume) the study in ``study_file`` into ``out_dir``, then (``report``) write
    its results and report (plots as ``fmt``); ``progress`` None shows a bar only when stderr is
    a terminal; ``phases`` (a :class:`wmr_sense.progress.Progress`) shows the report's phases
    and collects its files."""
    if not 1 <= scale <= MAX_SCALE:
        raise ConfigError("<command line>", "--scale", f"must be a whole number from 1 to {MAX_SCALE}")
    out = check_study_folder(out_dir)
    runner.start()          # workers start up while the study is checked
    try:
        return _run_started(study_file, out, runner, retry_failed, new, scale, progress, report, fmt, phases)
    finally:
        runner.stop()


def _run_started(study_file, out: Path, runner, retry_failed, new, scale, progress, report, fmt,
                 phases) -> StudyOutcome:
    from contextlib import nullcontext

    from tqdm import tqdm

    phase = phases.phase if phases is not None else (lambda name, total=None: nullcontext(None))
    with phase("checking the study and its base scenario"):
        study = load_study(study_file)
        validate_study(study)
    trials = study_trials(study, scale)
    meta = {"study_name": study.spec.name, "study_file": str(study.file),
            "study_spec": study.spec.model_dump(mode="json")}
    make_study_folder(out)
    with Store.create_or_resume(out / STORE_NAME, study.hash, meta, new=new) as store:
        stored_scale = store.meta().get("scale", 1)
        if scale > stored_scale:
            store.set_meta("scale", scale)
        planned = len(study_trials(study, max(scale, stored_scale)))
        store.set_meta("planned_trials", planned)
        todo = pending_trials(trials, store.statuses(), retry_failed)
        by_key = {t.key: t for t in todo}
        bar = tqdm(total=len(trials), initial=len(trials) - len(todo), unit="trial", file=sys.stderr,
                   desc=study.spec.name, disable=(not sys.stderr.isatty()) if progress is None else not progress,
                   dynamic_ncols=True)
        failed = 0
        try:
            with phase(f"running {len(todo)} of {len(trials)} trials"):
                for result in runner.results(trial_task(study, t) for t in todo):
                    store.write_trial(by_key[result["key"]], result)
                    failed += result["status"] == "failed"
                    bar.update(1)
        finally:
            bar.close()
    if report:
        info = write_report(out, fmt, phases)
        if phases is not None:
            phases.wrote([out / STORE_NAME, *info["files"]])
    return StudyOutcome(len(trials), len(trials) - len(todo), len(todo), failed, out / STORE_NAME)
