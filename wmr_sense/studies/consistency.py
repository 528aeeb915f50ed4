"""Monte-Carlo consistency of a filter over the trials of a study point (Bar-Shalom, Li and
Kirubarajan 2001, Sec. 5.4.2): the average NEES over the N runs at each time,

    ANEES(k) = (1/N) sum_i e_i(k)^T P_i(k)^-1 e_i(k),

is N^-1 chi-square(N n) for a consistent filter (n = 3 pose dof), so its two-sided 95 % band is
[chi2(0.025; N n) / N, chi2(0.975; N n) / N] - for 30 runs [2.19, 3.94], far narrower than the
one-run band [0.216, 9.35].  The same for each sensor's NIS: at an update time the sum of the
runs' NIS is chi-square(sum of their dimensions).  A point is ``consistent`` when its ANEES lies
inside the band for at least ``min_share`` of the time (0.9 by default, against the 95 % a
consistent filter gives).

The per-run series come from each trial's summary (``estimation.series``, written by
:func:`wmr_sense.estimators.metrics.consistency_metrics`).
"""
from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Optional

import numpy as np

from ..estimators.gating import chi2_quantile

POSE_DOF = 3


def _band(dof_total, runs, probability: float):
    a = 0.5 * (1.0 - probability)
    return chi2_quantile(a, dof_total) / runs, chi2_quantile(1.0 - a, dof_total) / runs


def average_nees(series: list[dict], probability: float = 0.95, min_share: float = 0.9) -> Optional[dict]:
    """ANEES per logged time over the runs ``series`` (each ``{"time_s": [...], "nees": [...]}``),
    on the times all runs share (a run that ended early shortens the common span).  Returns the
    time, ANEES, the N-run band, the shares of time inside / above / below and the verdict."""
    runs = [s for s in series if s and s.get("nees")]
    if not runs:
        return None
    n = min(len(s["nees"]) for s in runs)
    t = np.asarray(runs[0]["time_s"][:n], dtype=float)
    v = np.array([[np.nan if a is None else a for a in s["nees"][:n]] for s in runs], dtype=float)
    ok = np.all(np.isfinite(v), axis=0)
    N = len(runs)
    lo, hi = _band(POSE_DOF * N, N, probability)
    anees = np.mean(v, axis=0)
    a = anees[ok]
    inside = float(np.mean((a >= lo) & (a <= hi))) if a.size else float("nan")
    return {"runs": N, "time_s": t, "anees": np.where(ok, anees, np.nan), "band": (lo, hi),
            "anees_mean": float(np.mean(a)) if a.size else float("nan"),
            "share_in_band": inside,
            "share_above_band": float(np.mean(a > hi)) if a.size else float("nan"),
            "share_below_band": float(np.mean(a < lo)) if a.size else float("nan"),
            "consistent": bool(a.size and inside >= min_share)}


def average_nis(series: list[dict], probability: float = 0.95) -> dict[str, dict]:
    """Per sensor: the average NIS at each update time over the runs that updated then, with the
    band chi2(sum of dims) / runs at that time; the share of update times inside it."""
    by_sensor: dict = defaultdict(lambda: defaultdict(lambda: [0.0, 0, 0]))   # sensor -> t -> [sum nis, sum dim, runs]
    for s in series:
        for sensor, rows in (s or {}).get("nis", {}).items():
            for t, nis, dim in rows:
                cell = by_sensor[sensor][round(float(t), 6)]
                cell[0] += nis
                cell[1] += int(dim)
                cell[2] += 1
    out = {}
    for sensor, cells in by_sensor.items():
        times = np.array(sorted(cells))
        sums = np.array([cells[k] for k in times], dtype=float)
        anis = sums[:, 0] / sums[:, 2]
        lo, hi = np.array([_band(d, r, probability) for d, r in zip(sums[:, 1].astype(int), sums[:, 2])]).T
        norm = sums[:, 1] / sums[:, 2]                   # mean dimension: the expected ANIS
        out[sensor] = {"time_s": times, "anis": anis, "low": lo, "high": hi, "mean_dim": norm,
                       "anis_over_dim": float(np.sum(sums[:, 0]) / np.sum(sums[:, 1])),
                       "share_in_band": float(np.mean((anis >= lo) & (anis <= hi))),
                       "share_below_band": float(np.mean(anis < lo))}
    return out


def trial_series(trial: dict) -> Optional[dict]:
    """A stored trial's per-run series (None for a failed trial or an estimator without one)."""
    summary = trial.get("summary") or {}
    return (summary.get("estimation") or {}).get("series")


def point_consistency(trials: list[dict], probability: float = 0.95, min_share: float = 0.9) -> Optional[dict]:
    """ANEES and ANIS of one point's finished trials."""
    series = [trial_series(t) for t in trials if t.get("status") == "ok"]
    series = [s for s in series if s]
    nees = average_nees(series, probability, min_share)
    if nees is None:
        return None
    return {"nees": nees, "nis": average_nis(series, probability)}


def plot_anees(path: Path, result: dict, title: str, fmt: str = "png") -> None:
    """The standard ANEES plot: average NEES over the runs against time, the N-run 95 % band, and
    each sensor's ANIS / mean dimension with its band (log scale)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    nees, nis = result["nees"], result["nis"]
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    ax = axes[0]
    lo, hi = nees["band"]
    ax.plot(nees["time_s"], nees["anees"], lw=1.0, label=f"ANEES over {nees['runs']} runs")
    ax.axhspan(lo, hi, color="tab:green", alpha=0.2, label=f"95 % band [{lo:.2f}, {hi:.2f}]")
    ax.axhline(POSE_DOF, color="k", lw=0.6, ls="--", label="expected (3)")
    ax.set_yscale("log")
    ax.set_ylabel("average NEES (pose, 3 dof)")
    ax.set_title(f"{title}: {100 * nees['share_in_band']:.0f} % of the time inside the band "
                 f"({'consistent' if nees['consistent'] else 'not consistent'})")
    ax.legend(loc="upper right", fontsize=8)
    ax = axes[1]
    for sensor, r in sorted(nis.items()):
        line, = ax.plot(r["time_s"], r["anis"] / r["mean_dim"], lw=0.8, label=f"{sensor} ANIS / dim")
        ax.fill_between(r["time_s"], r["low"] / r["mean_dim"], r["high"] / r["mean_dim"], color=line.get_color(),
                        alpha=0.15, label=f"{sensor} 95 % band")
    ax.axhline(1.0, color="k", lw=0.6, ls="--")
    ax.set_yscale("log")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("average NIS / dimension")
    if nis:
        ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, format=fmt, dpi=110)
    plt.close(fig)


def report_section(out: Path, trials: list[dict], pstats: list[dict], name: str, fmt: str = "png") -> tuple[str, list]:
    """The study report's Monte-Carlo consistency section (markdown) and its plot files: per point
    the ANEES mean, the share of time inside the N-run band, the verdict, ANIS per sensor."""
    by_point = defaultdict(list)
    for t in trials:
        by_point[t["point_index"]].append(t)
    rows, files = [], []
    for p in pstats:
        res = point_consistency(by_point[p["point"]])
        if res is None:
            continue
        nees = res["nees"]
        rel = f"plots/anees_point{p['point']}.{fmt}"
        (out / "plots").mkdir(exist_ok=True)
        params = ", ".join(f"{k} = {v}" for k, v in p["params"].items())
        plot_anees(out / rel, res, f"{name} point {p['point']}" + (f" ({params})" if params else ""), fmt)
        files.append(out / rel)
        nis = "; ".join(f"{s}: {r['anis_over_dim']:.2f}, {100 * r['share_in_band']:.0f} % in band"
                        for s, r in sorted(res["nis"].items()))
        rows.append((p, nees, nis, rel))
    if not rows:
        return "", files
    L = ["## Monte-Carlo consistency", "",
         "The average NEES over a point's N runs at each logged time (ANEES), against the 95 % band of "
         "chi-square(3N)/N; a point is *consistent* when the ANEES is inside the band for at least 90 % "
         "of the time. ANIS/dim is the sensor's NIS summed over runs and update times divided by the "
         "summed dimensions (1 for a consistent filter), with the share of update times inside its band.", "",
         "| point | runs | ANEES mean | band | inside | above | below | consistent | ANIS/dim per sensor |",
         "|---|---|---|---|---|---|---|---|---|"]
    for p, nees, nis, _ in rows:
        lo, hi = nees["band"]
        L.append(f"| {p['point']} | {nees['runs']} | {nees['anees_mean']:.3g} | [{lo:.2f}, {hi:.2f}] | "
                 f"{100 * nees['share_in_band']:.0f} % | {100 * nees['share_above_band']:.0f} % | "
                 f"{100 * nees['share_below_band']:.0f} % | {'yes' if nees['consistent'] else 'no'} | {nis} |")
    L.append("")
    for p, _, _, rel in rows:
        L += [f"![ANEES point {p['point']}]({rel})", ""]
    return "\n".join(L) + "\n", files
