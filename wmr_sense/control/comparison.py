"""Controller report: one scenario (world, robot, sensors, estimator, reference, seed) run with a set
of controllers, each fed by the truth and by the estimate, and a table of how much each degrades.

Metrics per run (truth pose against the reference): final and RMS position error, the time after
which the error stays below ``converge_m``, and the control effort RMS |u| (in the robot's input
units).  ``degradation`` = RMS error estimate-fed / RMS error truth-fed.
"""
from __future__ import annotations

import csv
import warnings
from pathlib import Path

import numpy as np

from ..errors import ConfigError


def run_metrics_for(signals: dict, converge_m: float) -> dict:
    """Tracking metrics of one run from its logged signals."""
    t = signals["time_s"]
    err = np.hypot(signals["true_x"] - signals["ref_x"], signals["true_y"] - signals["ref_y"])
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
                        overrides: dict | None = None) -> list[dict]:
    """Run ``scenario_path`` once per controller (name -> controller mapping) and feedback mode.
    Returns one row per controller with the truth-fed and estimate-fed metrics."""
    from ..sim.loop import run_loop
    from ..sim.scenario import load_scenario

    if not controllers:
        raise ConfigError(str(scenario_path), "controllers", "give at least one controller")
    rows = []
    for name, ctl in controllers.items():
        row: dict = {"controller": name, "type": ctl.get("type")}
        for feedback in ("truth", "estimate"):
            ov = dict(overrides or {}, controller=ctl, feedback=feedback)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                sc = load_scenario(scenario_path, ov)
            result = run_loop(sc)
            m = run_metrics_for(result.log.signals(), converge_m)
            m["completed"] = bool(result.completed)
            row.update({f"{feedback}_{k}": v for k, v in m.items()})
        row["degradation"] = row["estimate_rms_error_m"] / max(row["truth_rms_error_m"], 1e-12)
        rows.append(row)
    return rows


def write_report(rows: list[dict], folder: str | Path) -> list[Path]:
    """comparison.csv and comparison.png (RMS error truth- vs estimate-fed per controller)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    csv_path = folder / "comparison.csv"
    with csv_path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    names = [r["controller"] for r in rows]
    x = np.arange(len(rows))
    fig, ax = plt.subplots(figsize=(max(5, 1.2 * len(rows)), 4))
    ax.bar(x - 0.2, [r["truth_rms_error_m"] for r in rows], 0.4, label="truth-fed")
    ax.bar(x + 0.2, [r["estimate_rms_error_m"] for r in rows], 0.4, label="estimate-fed")
    ax.set_xticks(x, names, rotation=20)
    ax.set_ylabel("RMS tracking error (m)")
    ax.legend()
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    png = folder / "comparison.png"
    fig.savefig(png, dpi=100)
    plt.close(fig)
    return [csv_path, png]
