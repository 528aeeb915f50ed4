"""Truth-fed against estimate-fed: one scenario (world, robot, sensors, estimator, reference, seed)
run with one or several controllers, each fed by the truth and by the estimate.

Metrics per run (the true position of the point each law tracks - Q, or point C for the point-C
laws - against the reference): final and RMS position error, the time after which the error stays
below ``converge_m``, the control effort RMS |u| (in the robot's input units), and the estimate's
own position RMSE.  ``degradation`` = RMS error estimate-fed / RMS
error truth-fed: "which controller degrades least when it only has the estimate?"
"""
from __future__ import annotations

import csv
import warnings
from pathlib import Path

import numpy as np

from ..errors import ConfigError


def tracking_error(signals: dict, point=None, state_names=("x", "y", "phi")) -> np.ndarray:
    """|p - reference| per logged sample, p the true tracked point: ``point`` maps the true states
    as columns (dim, N) to points (2, N) (a controller's ``tracked_point``); None: Q."""
    if point is None:
        p = np.vstack([signals["true_x"], signals["true_y"]])
    else:
        p = point(np.vstack([signals[f"true_{n}"] for n in state_names]))
    return np.hypot(p[0] - signals["ref_x"], p[1] - signals["ref_y"])


def run_metrics_for(signals: dict, converge_m: float, err: np.ndarray | None = None) -> dict:
    """Tracking metrics of one run from its logged signals; ``err`` is the tracked point's
    :func:`tracking_error` (default: Q's)."""
    t = signals["time_s"]
    err = tracking_error(signals) if err is None else err
    u = np.column_stack([signals[k] for k in sorted(signals) if k.startswith("u_")])
    above = np.nonzero(err > converge_m)[0]
    if len(above) == 0:
        t_conv = 0.0
    elif above[-1] == len(err) - 1:
        t_conv = float("nan")            # never converged
    else:
        t_conv = float(t[above[-1] + 1])
    return {"final_error_m": float(err[-1]), "rms_error_m": float(np.sqrt(np.mean(err**2))),
            "converge_time_s": t_conv, "effort_rms": float(np.sqrt(np.mean(np.sum(u**2, axis=1))))}


def compare_controllers(scenario_path: str | Path, controllers: dict[str, dict], converge_m: float = 0.05,
                        overrides: dict | None = None, progress=None) -> list[dict]:
    """Run ``scenario_path`` once per controller (name -> controller mapping) and feedback mode.
    Returns one row per controller with the truth-fed and estimate-fed metrics.  ``progress``
    (a :class:`wmr_sense.progress.Progress`) shows each run as a phase.  The rows come from the
    runs' signals, so each run simulates only the sensors its estimator and controller read
    (:func:`wmr_sense.sim.readers.sensors_read`: the signals are those of a run of every sensor)."""
    from ..progress import Progress
    from ..sim.loop import run_loop
    from ..sim.readers import sensors_read
    from ..sim.scenario import load_scenario

    progress = progress or Progress("compare", quiet=True)

    if not controllers:
        raise ConfigError(str(scenario_path), "controllers", "give at least one controller")
    rows = []
    for name, ctl in controllers.items():
        row: dict = {"controller": name, "type": ctl.get("type")}
        for feedback in ("truth", "estimate"):
            ov = dict(overrides or {}, controller=ctl, feedback=feedback)
            with progress.phase(f"{name}, {feedback}-fed: loading"):
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    sc = load_scenario(scenario_path, ov)
            with progress.phase(f"{name}, {feedback}-fed: simulating", total=100) as update:
                result = run_loop(sc, update if progress.tty and not progress.quiet else None, sensors_read(sc))
            signals = result.log.signals()
            err = tracking_error(signals, sc.controller.tracked_point, sc.robot.state_names)
            m = run_metrics_for(signals, converge_m, err)
            row["point"] = sc.controller.tracked_point_label
            row["scenario"], row["seed"] = sc.spec.name, sc.spec.seed
            row[f"{feedback}_signals"] = dict(signals, tracking_error=err)
            m["completed"] = bool(result.completed)
            m["estimation_rmse_m"] = float(np.sqrt(np.mean((signals["est_x"] - signals["true_x"]) ** 2
                                                           + (signals["est_y"] - signals["true_y"]) ** 2)))
            row.update({f"{feedback}_{k}": v for k, v in m.items()})
        row["degradation"] = row["estimate_rms_error_m"] / max(row["truth_rms_error_m"], 1e-12)
        rows.append(row)
    return rows


TABLE = [("RMS error truth-fed (m)", "truth_rms_error_m"), ("RMS error estimate-fed (m)", "estimate_rms_error_m"),
         ("final error truth-fed (m)", "truth_final_error_m"), ("final error estimate-fed (m)", "estimate_final_error_m"),
         ("converged truth-fed (s)", "truth_converge_time_s"), ("converged estimate-fed (s)", "estimate_converge_time_s"),
         ("effort estimate-fed", "estimate_effort_rms"), ("estimate RMSE (m)", "estimate_estimation_rmse_m"),
         ("degradation", "degradation")]


def markdown_table(rows: list[dict]) -> str:
    """The comparison as a Markdown table, one row per controller."""
    head = "| controller | tracked point | " + " | ".join(t for t, _ in TABLE) + " |"
    sep = "|---|---|" + "---:|" * len(TABLE)
    lines = [head, sep]
    for r in rows:
        lines.append(f"| {r['controller']} | {r['point']} | " + " | ".join(f"{r[k]:.4g}" for _, k in TABLE) + " |")
    return "\n".join(lines) + "\n"


def write_report(rows: list[dict], folder: str | Path, fmt: str = "png") -> list[Path]:
    """comparison.csv, comparison.md, comparison.png (RMS error truth- vs estimate-fed per
    controller) and comparison_errors.png (tracking and estimation errors over time); the
    figures as ``fmt`` (png, svg or pdf)."""
    from ..viz.comparison_plots import plot_comparison, plot_errors_over_time

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    csv_path = folder / "comparison.csv"
    fields = [k for k in rows[0] if not k.endswith("_signals")]
    with csv_path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    md_path = folder / "comparison.md"
    md_path.write_text(markdown_table(rows))
    what = f"{rows[0]['scenario']}, seed {rows[0]['seed']}"
    return [csv_path, md_path, plot_comparison(rows, folder / "comparison.png", what, fmt),
            plot_errors_over_time(rows, folder / "comparison_errors.png", what, fmt)]
