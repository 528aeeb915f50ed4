"""Study outputs from the store alone: results.csv / results.parquet (one row per trial),
report.md (a table per metric: mean, std, 95 % CI per point; failed points marked), report.html
(the same, self-contained, see :mod:`wmr_sense.studies.report_html`) and plots (each metric
against each swept parameter with CI bands; heat maps for two-way grids; none for a metric that
is the same in every trial).
Every file is written to a temporary name and renamed, so a full disk never leaves a torn one."""
from __future__ import annotations

import csv
import io
import math
import os
import re
from collections import defaultdict
from pathlib import Path

from ..errors import WmrSenseError
from .spec import Axis, GridAxis, RangeAxis, value_label
from .stats import Summary, summarize
from .store import Store, _is_disk_full

# Plain-language meaning of the common summary fields, for readers of report.md.
METRIC_MEANINGS = {
    "tracking_rms_m": "RMS distance between the true robot position and the reference (m)",
    "tracking_final_m": "distance between the true robot position and the reference at the end (m)",
    "tracking_max_m": "largest distance between the true robot position and the reference (m)",
    "tracking_heading_rms_rad": "RMS heading difference between the robot and the reference (rad)",
    "position_rmse_m": "RMS distance between the estimated and the true position (m)",
    "heading_rmse_rad": "RMS difference between the estimated and the true heading (rad)",
    "position_error_final_m": "distance between the estimated and the true position at the end (m)",
    "position_error_max_m": "largest distance between the estimated and the true position (m)",
    "path_length_m": "distance travelled by the robot (m)",
    "nees_mean": "mean normalized estimation error squared of the pose (3 for a consistent filter)",
    "nees_share_in_band": "share of samples whose pose NEES lies inside the 95 % chi-square(3) band",
    "inside_2sigma_share": "share of samples whose true position lies inside the filter's 2-sigma position ellipse",
    "consistent": "1 when at least 80 % of the NEES samples lie in the band and the filter never diverged, else 0",
    "gate_rejections": "number of measurements the filter's gate refused, all sensors",
    "wall_time_s": "computer time the run took (s); depends on the machine",
    "completed": "1 when the run reached its end, 0 when it stopped early (collision, divergence)",
}


COUNT_MEANINGS = {
    "readings": "number of readings sensor '{}' produced",
    "valid": "number of valid readings of sensor '{}'",
    "updates": "number of readings of sensor '{}' the estimator processed",
    "rejected": "number of readings of sensor '{}' the estimator's gate refused (outliers by its NIS test)",
}


def metric_meaning(metric: str) -> str | None:
    """A sentence saying what a metric is, for readers of the report (None when unknown)."""
    parts = metric.split(".")
    if len(parts) == 3 and parts[0] == "sensors" and parts[2] in COUNT_MEANINGS:
        return COUNT_MEANINGS[parts[2]].format(parts[1])
    if len(parts) == 2 and parts[0] == "events":
        return f"number of '{parts[1]}' events in the run"
    return METRIC_MEANINGS.get(metric)


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "_", name).strip("_")


def axes_from_meta(meta: dict) -> list[Axis]:
    spec = meta["study_spec"]
    axes = []
    for path, a in spec.get("grid", {}).items():
        g = GridAxis(values=a) if isinstance(a, list) else GridAxis(**a)
        axes.append(Axis(path, "grid", tuple(g.values), tuple(g.labels) if g.labels else None))
    for path, r in (spec.get("sample") or {}).get("ranges", {}).items():
        axes.append(Axis(path, "sample", range=RangeAxis(**r)))
    return axes


def _cell(v) -> object:
    if v is None or isinstance(v, (int, float, str, bool)):
        return v
    return value_label(v)


def trial_table(meta: dict, trials: list[dict]) -> tuple[list[str], list[dict]]:
    """One flat row per trial (parameters, seed, status, metrics, timing, error)."""
    axes = [a.path for a in axes_from_meta(meta)]
    metrics = list(meta["study_spec"]["metrics"])
    cols = ["point", *axes, "replicate", "seed", "status", *metrics, "trial_wall_time_s", "trial_cpu_time_s",
            "worker", "error"]
    rows = []
    for t in trials:
        row = {"point": t["point_index"], "replicate": t["replicate"], "seed": t["seed"], "status": t["status"],
               "trial_wall_time_s": t["wall_time_s"], "trial_cpu_time_s": t["cpu_time_s"], "worker": t["worker"],
               "error": (t["error"] or "").split("\n", 1)[0] or None}
        row.update({a: _cell(t["params"].get(a)) for a in axes})
        row.update({m: t["metrics"].get(m) for m in metrics})
        rows.append(row)
    return cols, rows


def _atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        tmp.write_bytes(data)
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        if _is_disk_full(exc):
            raise WmrSenseError(f"the disk is full: could not write {path}; the study store is unaffected - "
                                f"free some space and run `wmr-sense study-report {path.parent}`") from None
        raise WmrSenseError(f"could not write {path}: {exc}") from None


def csv_bytes(cols, rows) -> bytes:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r[k] is None else r[k]) for k in cols})
    return buf.getvalue().encode()


def parquet_bytes(cols, rows) -> bytes:
    import pyarrow as pa
    import pyarrow.parquet as pq

    arrays = {}
    for c in cols:
        vals = [r[c] for r in rows]
        numeric = all(v is None or (isinstance(v, (int, float)) and not isinstance(v, bool)) for v in vals)
        arrays[c] = pa.array([None if v is None else (float(v) if numeric else str(v)) for v in vals],
                             type=pa.float64() if numeric else pa.string())
    for c in ("point", "replicate", "seed"):
        arrays[c] = pa.array([r[c] for r in rows], type=pa.int64())
    sink = pa.BufferOutputStream()
    pq.write_table(pa.table(arrays), sink)
    return sink.getvalue().to_pybytes()


# ---------------------------------------------------------------------------- per-point stats
def point_stats(meta: dict, trials: list[dict]) -> list[dict]:
    """One entry per point: its parameters, trial counts, first error and per-metric Summary."""
    metrics = meta["study_spec"]["metrics"]
    by_point = defaultdict(list)
    for t in trials:
        by_point[t["point_index"]].append(t)
    out = []
    for idx in sorted(by_point):
        ts = by_point[idx]
        failed = [t for t in ts if t["status"] == "failed"]
        out.append({"point": idx, "params": ts[0]["params"], "n_trials": len(ts), "n_failed": len(failed),
                    "error": (failed[0]["error"] or "").split("\n", 1)[0] if failed else None,
                    "stats": {m: summarize([t["metrics"].get(m) for t in ts if t["status"] == "ok"], method=None)
                              for m in metrics}})
    return out


def _fmt(x: float) -> str:
    return "—" if x is None or not math.isfinite(x) else f"{x:.4g}"


def _note(p: dict, s: Summary) -> str:
    if p["n_failed"] == p["n_trials"]:
        return f"**FAILED** (all {p['n_trials']} trials): {p['error']}"
    parts = []
    if p["n_failed"]:
        parts.append(f"**{p['n_failed']} of {p['n_trials']} trials failed**: {p['error']}")
    missing = p["n_trials"] - p["n_failed"] - s.n
    if missing:
        parts.append(f"{missing} run(s) gave no value")
    return "; ".join(parts)


def _md_escape(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


# ---------------------------------------------------------------------------- plots
def _numeric(values) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def log_spaced(values) -> bool:
    """Positive numbers spanning at least a factor 10 whose logarithms are closer to evenly
    spaced than the numbers themselves (a grid like 0.1, 0.3, 1, 3, 10)."""
    import numpy as np

    v = np.sort(np.unique(np.asarray([float(x) for x in values])))
    if v.size < 3 or v[0] <= 0 or v[-1] / v[0] < 10:
        return False
    spread = lambda d: float(np.std(d) / np.mean(d))  # noqa: E731
    return spread(np.diff(np.log(v))) < spread(np.diff(v))


def log_axis(axis: Axis, values) -> bool:
    """Whether ``axis`` is drawn on a log scale: a log-sampled range, or a log-spaced grid."""
    if axis.kind == "sample":
        return bool(axis.range.log)
    return _numeric(values) and log_spaced(values)


def constant_metric(metric: str, trials: list[dict]) -> float | None:
    """The one value every finished trial gave for ``metric`` (None when it varies or none)."""
    vals = {t["metrics"].get(metric) for t in trials if t["status"] == "ok"}
    vals.discard(None)
    if len(vals) == 1:
        v = next(iter(vals))
        return v if isinstance(v, (int, float)) and math.isfinite(v) else None
    return None


def _save(fig, path: Path, fmt: str, right: float = 0.97) -> None:
    from ..viz.style import figure_bytes

    fig.subplots_adjust(left=0.14, right=right, bottom=0.17, top=0.89)    # fixed margins: tight_layout is slow
    _atomic_write(path, figure_bytes(fig, fmt))


def _ci_words(n_max: int, method: str) -> str:
    if n_max < 2:
        return "one trial per point, no interval"
    return f"mean and 95 % CI ({'bootstrap' if method == 'bootstrap' else 'Student t'})"


def plot_metric_vs_axis(path: Path, metric: str, axis: Axis, axes: list[Axis], trials: list[dict],
                        study: str = "", fmt: str = "png") -> None:
    """``metric`` against ``axis``: mean and 95 % CI band (when a point has two trials or more),
    one line per combination of the other grid axes (sampled axes are pooled), each with one
    colour; x marks where every trial failed.  Log-spaced grids get a log axis."""
    from ..viz.labels import axis_label, metric_label
    from ..viz.style import ROLE, SeriesColours, plt, title

    others = [a for a in axes if a.kind == "grid" and a.path != axis.path]
    groups = defaultdict(lambda: defaultdict(list))
    names = {}
    for t in trials:
        series = tuple(value_label(t["params"][a.path]) for a in others)
        names[series] = ", ".join(f"{axis_label(a.path)} = {a.label(t['params'][a.path])}" for a in others) or None
        groups[series][value_label(t["params"][axis.path])].append(t)
    raw = {value_label(t["params"][axis.path]): t["params"][axis.path] for t in trials}
    numeric = _numeric(raw.values())
    if numeric:
        order = sorted(raw, key=lambda k: raw[k])
    else:
        order = [k for k in dict.fromkeys(value_label(v) for v in axis.values) if k in raw]
    pos = {k: (float(raw[k]) if numeric else i) for i, k in enumerate(order)}
    colours = SeriesColours()
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    n_max, methods, dead_shown = 0, set(), False
    for series, by_x in sorted(groups.items()):
        xs, mean, lo, hi, dead = [], [], [], [], []
        for k in order:
            if k not in by_x:
                continue
            s = summarize([t["metrics"].get(metric) for t in by_x[k] if t["status"] == "ok"], method=None)
            if s.n == 0:
                dead.append(pos[k])
                continue
            n_max = max(n_max, s.n)
            methods.add(s.method)
            xs.append(pos[k])
            mean.append(s.mean)
            lo.append(s.ci_low if math.isfinite(s.ci_low) else s.mean)
            hi.append(s.ci_high if math.isfinite(s.ci_high) else s.mean)
        c = colours[str(series)]
        ax.plot(xs, mean, "o-" if numeric else "o", color=c, label=names[series])
        if n_max >= 2:
            if numeric and len(xs) > 1:
                ax.fill_between(xs, lo, hi, color=c, alpha=0.2, linewidth=0)
            else:
                ax.errorbar(xs, mean, yerr=[[m - a for m, a in zip(mean, lo)], [b - m for m, b in zip(mean, hi)]],
                            fmt="none", ecolor=c, capsize=4)
        if dead:
            ax.plot(dead, [0.0] * len(dead), "x", color=ROLE["failed"], markersize=10, mew=2,
                    label=None if dead_shown else "all trials failed")
            dead_shown = True
    if not numeric:
        ax.set_xlim(-0.5, len(order) - 0.5)
        ax.set_xticks(range(len(order)))
        ax.set_xticklabels([axis.label(raw[k]) for k in order], rotation=15)
    elif log_axis(axis, raw.values()):
        ax.set_xscale("log")
        if axis.kind == "grid":                  # ticks at the grid's values, written plainly
            ticks = sorted(float(raw[k]) for k in order)
            ax.set_xticks(ticks, [f"{v:g}" for v in ticks])
            ax.minorticks_off()
    ax.set_xlabel(axis_label(axis.path) + (" (log scale)" if ax.get_xscale() == "log" else ""))
    ax.set_ylabel(metric_label(metric))
    method = "bootstrap" if methods == {"bootstrap"} else "t"
    ax.set_title(title(f"{metric_label(metric)}: {_ci_words(n_max, method)}", study), fontsize=9)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)
    _save(fig, path, fmt)


def plot_heatmap(path: Path, metric: str, ax_x: Axis, ax_y: Axis, stats_by_point: list[dict],
                 study: str = "", fmt: str = "png") -> None:
    """Mean of ``metric`` over a two-way grid; cells where every trial failed are marked."""
    import numpy as np

    from ..viz.labels import axis_label, metric_label
    from ..viz.style import ROLE, SEQUENTIAL, plt, title

    xs, ys = list(ax_x.values), list(ax_y.values)
    grid = np.full((len(ys), len(xs)), np.nan)
    failed = []
    for p in stats_by_point:
        i, j = ys.index(p["params"][ax_y.path]), xs.index(p["params"][ax_x.path])
        s = p["stats"][metric]
        grid[i, j] = s.mean
        if s.n == 0:
            failed.append((j, i))
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    im = ax.imshow(grid, origin="lower", aspect="auto", cmap=SEQUENTIAL)
    fig.colorbar(im, ax=ax, label=f"{metric_label(metric)}, mean")
    mid = np.nanmean(grid) if np.isfinite(grid).any() else 0.0
    for i in range(len(ys)):
        for j in range(len(xs)):
            if math.isfinite(grid[i, j]):
                ax.text(j, i, f"{grid[i, j]:.3g}", ha="center", va="center", fontsize=8,
                        color="black" if grid[i, j] > mid else "white")
    for j, i in failed:
        ax.text(j, i, "FAILED", ha="center", va="center", color=ROLE["failed"], fontsize=8, fontweight="bold")
    ax.set_xticks(range(len(xs)))
    ax.set_xticklabels([ax_x.label(v) for v in xs])
    ax.set_yticks(range(len(ys)))
    ax.set_yticklabels([ax_y.label(v) for v in ys])
    ax.set_xlabel(axis_label(ax_x.path))
    ax.set_ylabel(axis_label(ax_y.path))
    ax.grid(False)
    ax.set_title(title(f"{metric_label(metric)}: mean over trials", study), fontsize=9)
    _save(fig, path, fmt, right=0.9)


# ---------------------------------------------------------------------------- report.md
def report_markdown(meta: dict, trials: list[dict], pstats: list[dict], plots: dict) -> str:
    spec = meta["study_spec"]
    axes = axes_from_meta(meta)
    n_ok = sum(t["status"] == "ok" for t in trials)
    n_failed = len(trials) - n_ok
    planned = meta.get("planned_trials")
    L = [f"# Study `{spec['name']}`", ""]
    if spec.get("description"):
        L += [spec["description"].strip(), ""]
    L += ["## What was run", "",
          f"- Base scenario: `{spec['scenario']}` (study file `{meta.get('study_file', '?')}`, "
          f"study hash `{meta['study_hash']}`, wmr-sense {meta.get('package_version', '?')})."]
    if spec.get("overrides"):
        L.append("- Fixed for every trial: " + ", ".join(f"`{k}` = {value_label(v)}" for k, v in spec["overrides"].items()) + ".")
    for a in axes:
        if a.kind == "grid":
            L.append(f"- Swept `{a.path}` over: " + ", ".join(a.label(v) for v in a.values) + ".")
        else:
            r = a.range
            L.append(f"- Sampled `{a.path}` in [{r.low:g}, {r.high:g}]{' (log scale)' if r.log else ''}"
                     f"{' (whole numbers)' if r.integer else ''}.")
    if spec.get("sample"):
        L.append(f"- Sampling: {spec['sample']['n']} {'Latin-hypercube' if spec['sample']['method'] == 'lhs' else 'random'}"
                 f" points, crossed with the grid.")
    L.append(f"- Each point was run with different random seeds ({spec['trials_per_point']} per point x scale "
             f"{meta.get('scale', 1)}), derived from the study seed {spec['seed']}; "
             + ("replicate r uses the same seed at every point, so points are compared on the same noise draws."
                if spec.get("seeding", "common") == "common" else "every trial has its own seed."))
    status = f"- Trials stored: {len(trials)}" + (f" of {planned} planned" if planned else "") + \
             f" ({n_ok} finished, {n_failed} failed)."
    if planned and len(trials) < planned:
        status += " **The study is incomplete**: run it again to finish the missing trials."
    L += [status, "", "## How to read the tables", "",
          "Each row is one point (one combination of the swept settings). *n* is the number of trials "
          "that gave a value, *mean* and *std* (sample standard deviation) are over those trials, and "
          "*95% CI* is the 95% confidence interval of the mean (shown when n >= 2): the percentile "
          "bootstrap for a metric whose values are all >= 0 (an error, a count, a share: its interval "
          "stays within the values and never below zero; exact enumeration of the resamples for small n), "
          "Student t otherwise; the column *CI* says which. "
          "A point whose trials raised an error is marked in the last column; a run that ended before "
          "a metric could be computed (for example a collision) gives no value.", ""]
    if n_failed:
        L += ["## Failed trials", "", "| point | parameters | replicate | seed | error |", "|---|---|---|---|---|"]
        for t in trials:
            if t["status"] == "failed":
                params = ", ".join(f"{k}={value_label(v)}" for k, v in t["params"].items())
                err = (t["error"] or "").split("\n", 1)[0]
                L.append(f"| {t['point_index']} | {_md_escape(params)} | {t['replicate']} | {t['seed']} | {_md_escape(err)} |")
        L.append("")
    for m in spec["metrics"]:
        L += [f"## `{m}`", ""]
        meaning = metric_meaning(m)
        if meaning:
            L += [meaning[0].upper() + meaning[1:] + ".", ""]
        heads = [a.path for a in axes]
        L.append("| point | " + " | ".join(f"`{h}`" for h in heads) + (" | " if heads else "") +
                 "n | mean | std | 95% CI | CI | note |")
        L.append("|" + "---|" * (len(heads) + 7))
        for p in pstats:
            s = p["stats"][m]
            ci = "—" if not math.isfinite(s.ci_low) else f"[{_fmt(s.ci_low)}, {_fmt(s.ci_high)}]"
            vals = [_md_escape(a.label(p["params"][a.path])) for a in axes]
            L.append(f"| {p['point']} | " + " | ".join(vals) + (" | " if vals else "") +
                     f"{s.n} | {_fmt(s.mean)} | {_fmt(s.std)} | {ci} | {s.method if s.n >= 2 else '—'} | "
                     f"{_md_escape(_note(p, s))} |")
        L.append("")
        const = constant_metric(m, trials)
        if const is not None:
            L += [f"Every finished trial gave {const:.6g}: no plot.", ""]
        for rel in plots.get(m, []):
            L += [f"![{m}]({rel})", ""]
    return "\n".join(L) + "\n"


def write_report(out_dir: str | Path, fmt: str = "png", progress=None, runs: bool = False) -> dict:
    """Rebuild every output of the study in ``out_dir`` from ``out_dir/study.sqlite``: the
    tables, report.md, report.html and the plots (``fmt``: png, svg or pdf; report.html embeds
    PNG and SVG plots and links PDF ones).  ``runs``: also run the lowest- and highest-valued
    trial of every metric again into ``runs/`` (same seed: the same run) with its plots and
    recording, linked from report.html.  Returns counts and ``files``, every file written."""
    from ..progress import Progress

    progress = progress or Progress("study-report", quiet=True)
    out = Path(out_dir)
    with progress.phase("loading the store"):
        with Store.read(out / "study.sqlite") as store:
            meta, trials = store.meta(), store.trials()
    files = []
    with progress.phase("writing the tables"):
        cols, rows = trial_table(meta, trials)
        _atomic_write(out / "results.csv", csv_bytes(cols, rows))
        _atomic_write(out / "results.parquet", parquet_bytes(cols, rows))
        files += [out / "results.csv", out / "results.parquet"]
        pstats = point_stats(meta, trials)
    axes = axes_from_meta(meta)
    plots: dict = defaultdict(list)
    name = meta["study_spec"]["name"]
    if trials and axes:
        (out / "plots").mkdir(exist_ok=True)
        grid = [a for a in axes if a.kind == "grid"]
        metrics = [m for m in meta["study_spec"]["metrics"] if constant_metric(m, trials) is None]
        with progress.phase(f"writing plots for {len(metrics)} metrics", total=len(metrics)) as update:
            for k, m in enumerate(metrics):
                for a in axes:
                    rel = f"plots/{_safe(m)}_vs_{_safe(a.path)}.{fmt}"
                    plot_metric_vs_axis(out / rel, m, a, axes, trials, name, fmt)
                    plots[m].append(rel)
                if len(grid) == 2 and len(axes) == 2:
                    rel = f"plots/{_safe(m)}_heatmap.{fmt}"
                    plot_heatmap(out / rel, m, grid[0], grid[1], pstats, name, fmt)
                    plots[m].append(rel)
                update((k + 1) / max(1, len(metrics)))
    files += [out / rel for rels in plots.values() for rel in rels]
    if runs:
        from ..progress import files_in
        from .report_html import extremes, rerun, run_folder_name

        done = set()
        for m in meta["study_spec"]["metrics"]:
            for kind, t in zip(("lowest", "highest"), extremes(m, trials) or ()):
                folder = run_folder_name(kind, m, t)
                if folder in done:
                    continue
                done.add(folder)
                (out / "runs").mkdir(exist_ok=True)
                files += files_in(rerun(out, meta, t, folder, progress))
    from .consistency import report_section    # Monte-Carlo ANEES / ANIS per point, with its plots
    consistency_md, consistency_files = report_section(out, trials, pstats, name, fmt)
    files += consistency_files
    with progress.phase("writing report.md and report.html"):
        _atomic_write(out / "report.md", (report_markdown(meta, trials, pstats, plots) + consistency_md).encode())
        from .report_html import report_html

        _atomic_write(out / "report.html", report_html(out, meta, trials, pstats, plots, fmt, consistency_md).encode())
        files += [out / "report.md", out / "report.html"]
    return {"trials": len(trials), "failed": sum(t["status"] == "failed" for t in trials),
            "points": len(pstats), "plots": sum(len(v) for v in plots.values()), "files": files}
