"""Monte-Carlo studies: sweeps of a scenario over dotted-path axes, seeded trials, runners
(local process pool, Dask), a resumable SQLite store and reports.  See docs/studies.md."""
from .execute import StudyOutcome, run_study
from .plan import Point, Trial, study_points, study_trials, trial_seed
from .report import write_report
from .runners import DaskRunner, LocalPool, Runner
from .spec import Study, StudySpec, load_study
from .store import Store, StoreError
from .trial import TrialTask, run_trial
from .validate import validate_study

__all__ = ["DaskRunner", "LocalPool", "Runner", "Point", "Store", "StoreError", "Study", "StudyOutcome", "StudySpec",
           "Trial", "TrialTask", "load_study", "run_study", "run_trial", "study_points", "study_trials",
           "trial_seed", "validate_study", "write_report"]
