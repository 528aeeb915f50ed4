"""Run a scenario and write its output folder (summary.json, logs, trajectory.png, recording.rrd).

Outputs go to a temporary sibling folder first and replace ``out_dir`` only when complete, so
an interrupted or failed run never truncates an earlier result (:mod:`wmr_sense.outputs`).
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Callable

import numpy as np

from .. import __version__
from ..estimators.metrics import estimation_summary
from ..outputs import replacing_folder
from ..progress import Progress
from .loop import RunResult, run_loop
from .metrics import run_metrics
from .scenario import Scenario


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    return str(o)


HEADLINE_ESTIMATION = ("nees_mean", "nees_share_in_band", "inside_2sigma_share", "consistent")


def summarize(sc: Scenario, result: RunResult) -> dict:
    signals = result.log.signals()
    counts: dict[str, dict] = {}
    for m in result.log.measurements:
        c = counts.setdefault(m.sensor, {"readings": 0, "valid": 0})
        c["readings"] += 1
        c["valid"] += int(m.valid)
    for _, rep in result.log.updates:
        c = counts.setdefault(rep.sensor, {"readings": 0, "valid": 0})
        c["updates"] = c.get("updates", 0) + 1
        c["rejected"] = c.get("rejected", 0) + int(not rep.accepted)
    rtf = result.sim_time_s / result.wall_time_s if result.wall_time_s > 0 else float("inf")
    estimation = estimation_summary(sc.estimator, signals, result.log.updates)
    metrics = run_metrics(signals, sc.estimator.uses_truth)
    for key in HEADLINE_ESTIMATION:
        if key in estimation:
            metrics[key] = estimation[key]
    if estimation:
        metrics["gate_rejections"] = int(sum(c.get("rejected", 0) for c in estimation.get("gate", {}).values()))
    events = list(result.log.events) + [dict(e, kind="divergence") for e in estimation.get("divergence", [])]
    out = {
        "scenario": sc.spec.name,
        "scenario_file": sc.file,
        "config_hash": sc.config_hash,
        "seed": sc.spec.seed,
        "package_version": __version__,
        "world": sc.world.name,
        "robot": sc.robot.name,
        "estimator": sc.estimator.type_name,
        "controller": sc.controller.type_name,
        "feedback": sc.spec.feedback,
        "completed": result.completed,
        "wall_time_s": result.wall_time_s,
        "sim_time_s": result.sim_time_s,
        "real_time_factor": rtf,
        "stage_time_s": result.stage_time_s,
        "events": sorted(events, key=lambda e: e["time_s"]),
        "sensors": counts,
        "metrics": metrics,
        "estimation": estimation,
    }
    if result.unsimulated:      # left out: no consumer read them (wmr_sense.sim.readers)
        out["sensors_not_simulated"] = list(result.unsimulated)
    if sc.others:       # a multi-robot run: each other robot's part of the summary, by name
        out["robots"] = {name: {k: v for k, v in summarize(other, result.others[name]).items() if k in ROBOT_KEYS}
                         for name, other in sc.others.items()}
    return out


ROBOT_KEYS = ("robot", "estimator", "controller", "feedback", "completed", "sim_time_s", "events", "sensors",
              "metrics", "estimation")


def write_outputs(folder: Path, sc: Scenario, result: RunResult, summary: dict, plots: bool = True,
                  fmt: str = "png", progress: Progress | None = None) -> None:
    """The logs and summary.json; with ``plots`` also the plots (``fmt``: png, svg or pdf) and
    recording.rrd.  ``progress`` shows each phase."""
    progress = progress or Progress("run", quiet=True)
    with progress.phase("writing the logs"):
        result.log.write_parquet(folder, sc.sensors)
        for name, other in sc.others.items():         # robots/<name>/: the same two tables per robot
            (folder / "robots" / name).mkdir(parents=True)
            result.others[name].log.write_parquet(folder / "robots" / name, other.sensors)
        (folder / "summary.json").write_text(json.dumps(summary, indent=2, default=_json_default) + "\n")
    if plots:
        with progress.phase("writing plots"):
            write_plots(folder, sc, result, summary, fmt)
        with progress.phase("writing the recording"):
            write_run_recording(folder, sc, result, summary)


def write_plots(folder: Path, sc: Scenario, result: RunResult, summary: dict, fmt: str = "png") -> None:
    from ..viz.error_plot import plot_errors
    from ..viz.estimation_plots import write_estimation_plots
    from ..viz.paths import other_paths
    from ..viz.style import title
    from ..viz.trajectory import plot_trajectory

    signals = result.log.signals()
    seed = sc.spec.seed
    plot_trajectory(folder / "trajectory.png", sc.world, signals, result.log.events,
                    title(f"{sc.robot.name}, {sc.controller.type_name}, {sc.estimator.type_name}", sc.spec.name, seed),
                    show_estimate=not sc.estimator.uses_truth, fmt=fmt, others=other_paths(sc, result))
    plot_errors(signals, folder / "errors.png", title("tracking errors (robot frame) and commands", sc.spec.name, seed),
                fmt=fmt)
    for name, other in sc.others.items():
        plot_trajectory(folder / "robots" / name / "trajectory.png", sc.world, result.others[name].log.signals(),
                        result.others[name].log.events,
                        title(f"{name}: {other.robot.name}, {other.controller.type_name}", sc.spec.name, seed),
                        show_estimate=not other.estimator.uses_truth, fmt=fmt, others=other_paths(sc, result, name))
    if summary["estimation"]:
        write_estimation_plots(folder, signals, result.log.updates, sc.world,
                               title(sc.estimator.type_name, sc.spec.name, seed), fmt=fmt)


def write_run_recording(folder: Path, sc: Scenario, result: RunResult, summary: dict) -> Path:
    """recording.rrd (see :mod:`wmr_sense.viz.recording`)."""
    from ..viz.paths import other_paths
    from ..viz.recording import write_recording

    signals = result.log.signals()
    every = max(1, int(round(len(signals["time_s"]) / max(1.0, summary["sim_time_s"] * 10))))
    return write_recording(folder / "recording.rrd", sc.world, sc.robot, signals, f"{sc.spec.name}-{sc.spec.seed}",
                           every, sensors=sc.sensors, measurements=result.log.measurements,
                           updates=result.log.updates, events=summary["events"], metrics=summary["metrics"],
                           title=f"{sc.spec.name}, seed {sc.spec.seed}", others=other_paths(sc, result))


def run_scenario(sc: Scenario, out_dir: str | Path | None = None, progress: Progress | None = None,
                 camera_frames: int = 0, plots: bool = True,
                 on_summary: Callable[[dict], None] | None = None, command: str = "run", fmt: str = "png") -> dict:
    """Run ``sc``; with ``out_dir`` write the outputs there (see :mod:`wmr_sense.outputs`: only
    a folder wmr-sense wrote is replaced, and only once the new one is complete).  Returns the
    summary; ``on_summary(summary)`` is called before the outputs are written.  ``progress``
    (a :class:`wmr_sense.progress.Progress`) shows the phases; None: silent.

    ``camera_frames = N`` (with ``out_dir``) also renders every N-th frame of each camera into
    ``frames/<camera>/`` and ``camera_frames.rrd`` (same recording id as ``recording.rrd``, so the
    viewer merges them); rendering draws no random numbers, so the run is unchanged.
    ``plots=False`` writes no plots and no recording.rrd; ``fmt`` is the plots' format (png, svg, pdf)."""
    progress = progress or Progress(command, quiet=True)
    if out_dir is None:
        summary = summarize(sc, _run_with_progress(sc, progress))
        if on_summary is not None:
            on_summary(summary)
        return summary
    with replacing_folder(out_dir, command) as tmp:
        recorder = None
        if camera_frames:
            from ..sensors.cameras.frames import CameraFrameRecorder

            recorder = CameraFrameRecorder(tmp, camera_frames, tmp / "camera_frames.rrd",
                                           f"{sc.spec.name}-{sc.spec.seed}")
            recorder.attach(sc.sensors)
        result = _run_with_progress(sc, progress)
        if recorder is not None:
            recorder.close()
        summary = summarize(sc, result)
        if recorder is not None:
            summary["camera_frames_written"] = recorder.written
        if on_summary is not None:
            on_summary(summary)
        write_outputs(tmp, sc, result, summary, plots, fmt, progress)
    return summary


def _run_with_progress(sc: Scenario, progress: Progress) -> RunResult:
    with progress.phase("simulating", total=100) as update:
        return run_loop(sc, update if progress.tty and not progress.quiet else None)
