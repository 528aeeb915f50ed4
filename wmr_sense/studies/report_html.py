"""``report.html``: a study's report as one self-contained page - the study spec, the grid,
per metric its table (mean, std, 95 % CI per point) and its plots embedded as data URIs, and the
best and worst trial per metric (with a link to its run folder when ``study-report --runs``
wrote one, and the command that reproduces it).  No script, no style sheet or font from the
network: the page opens offline and prints.
"""
from __future__ import annotations

import base64
import html
import math
import re
import shlex
from pathlib import Path

from .spec import value_label

MIME = {"png": "image/png", "svg": "image/svg+xml"}

CSS = """
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;margin:2em auto;max-width:70em;padding:0 1em;
color:#222;line-height:1.45}
h1{font-size:1.6em}h2{font-size:1.25em;border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:.6em 0;font-size:.9em}
th,td{border:1px solid #bbb;padding:.25em .6em;text-align:right}th{background:#eee}
td.l,th.l{text-align:left}pre{background:#f6f6f6;padding:.8em;overflow-x:auto;font-size:.85em}
figure{display:inline-block;margin:.5em 1em .5em 0}img{max-width:100%;height:auto;border:1px solid #ddd}
.failed{color:#D55E00;font-weight:bold}.note{color:#555;font-size:.9em}code{background:#f3f3f3;padding:0 .2em}
"""


def _e(text) -> str:
    return html.escape(str(text), quote=True)


def _fmt(x) -> str:
    return "—" if x is None or not isinstance(x, (int, float)) or not math.isfinite(x) else f"{x:.4g}"


def data_uri(path: Path) -> str | None:
    """The file as a data URI (PNG, SVG), None for a format a browser does not show inline."""
    mime = MIME.get(path.suffix.lstrip(".").lower())
    if mime is None:
        return None
    return f"data:{mime};base64,{base64.b64encode(path.read_bytes()).decode('ascii')}"


def extremes(metric: str, trials: list[dict]) -> tuple[dict, dict] | None:
    """(lowest, highest) finished trial for ``metric`` (ties: the first); None when no trial
    gave a value or every trial gave the same one."""
    ok = [t for t in trials if t["status"] == "ok" and isinstance(t["metrics"].get(metric), (int, float))
          and math.isfinite(t["metrics"][metric])]
    if not ok or len({t["metrics"][metric] for t in ok}) == 1:
        return None
    return min(ok, key=lambda t: t["metrics"][metric]), max(ok, key=lambda t: t["metrics"][metric])


def run_folder_name(kind: str, metric: str, trial: dict) -> str:
    safe = "".join(c if c.isalnum() else "_" for c in metric).strip("_")
    return f"runs/{kind}_{safe}_trial_{trial['point_index']}_{trial['replicate']}"


def scenario_path(meta: dict) -> Path:
    """The study's base scenario, resolved as the study resolved it (next to the study file)."""
    from ..config import resolve_path

    return resolve_path(meta["study_spec"]["scenario"], meta.get("study_file"))


def rerun(out: Path, meta: dict, trial: dict, folder: str, progress) -> Path:
    """Run one stored trial again (same scenario, overrides and seed: the same run) into
    ``out/folder`` with its plots and recording."""
    from ..sim.run import run_scenario
    from ..sim.scenario import load_scenario
    from .trial import import_plugins

    import_plugins(tuple(meta["study_spec"].get("plugins", ())))
    over = {**meta["study_spec"].get("overrides", {}), **trial["params"], "seed": trial["seed"]}
    sc = load_scenario(scenario_path(meta), over)
    run_scenario(sc, out / folder, progress=progress)
    return out / folder


def rerun_command(meta: dict, trial: dict) -> str:
    """The ``wmr-sense run`` command line that reproduces a trial (its seed and overrides)."""
    import json

    spec = meta["study_spec"]
    over = {**spec.get("overrides", {}), **trial["params"]}
    parts = ["wmr-sense", "run", str(scenario_path(meta)), "--seed", str(trial["seed"])]
    for k, v in over.items():
        parts += ["--set", f"{k}={json.dumps(v)}"]
    return " ".join(shlex.quote(p) for p in parts)


def markdown_block(md: str, out: Path) -> list[str]:
    """HTML of a report section written in the report's Markdown subset: ``## `` headings,
    pipe tables, ``![alt](plot)`` images (embedded like the others) and paragraphs."""
    H, table = [], []

    def flush():
        if table:
            rows = [[c.strip() for c in r.strip().strip("|").split("|")] for r in table
                    if not re.fullmatch(r"\|?[\s|:-]+\|?", r.strip())]
            H.append("<table>" + "".join("<tr>" + "".join(f"<{'th' if i == 0 else 'td'}>{_e(c)}</{'th' if i == 0 else 'td'}>"
                                                          for c in r) + "</tr>" for i, r in enumerate(rows)) + "</table>")
            table.clear()

    for line in md.splitlines():
        if line.startswith("|"):
            table.append(line)
            continue
        flush()
        img = re.fullmatch(r"!\[([^\]]*)\]\(([^)]+)\)", line.strip())
        if line.startswith("## "):
            H.append(f"<h2>{_e(line[3:])}</h2>")
        elif img:
            uri = data_uri(out / img.group(2))
            H.append(f'<figure><img src="{uri}" alt="{_e(img.group(1))}"></figure>' if uri else
                     f'<p><a href="{_e(img.group(2))}">{_e(img.group(2))}</a></p>')
        elif line.strip():
            H.append(f"<p>{_e(line)}</p>")
    flush()
    return H


def report_html(out: Path, meta: dict, trials: list[dict], pstats: list[dict], plots: dict, fmt: str,
                extra_md: str = "") -> str:
    """The page; ``extra_md``: further sections in Markdown (the Monte-Carlo consistency)."""
    from ..viz.labels import axis_label, metric_label, plain
    from .report import axes_from_meta, constant_metric, metric_meaning

    import yaml

    spec = meta["study_spec"]
    axes = axes_from_meta(meta)
    n_ok = sum(t["status"] == "ok" for t in trials)
    H = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
         '<meta name="viewport" content="width=device-width, initial-scale=1">',
         f"<title>Study {_e(spec['name'])}</title><style>{CSS}</style></head><body>",
         f"<h1>Study <code>{_e(spec['name'])}</code></h1>"]
    if spec.get("description"):
        H.append(f"<p>{_e(spec['description'].strip())}</p>")
    planned = meta.get("planned_trials")
    H.append(f"<p>{len(trials)} trials stored{f' of {planned} planned' if planned else ''}: {n_ok} finished, "
             f"{len(trials) - n_ok} failed. Study hash <code>{_e(meta.get('study_hash', '?'))}</code>, "
             f"wmr-sense {_e(meta.get('package_version', '?'))}.</p>")
    H += ["<h2>Study specification</h2>", f"<pre>{_e(yaml.safe_dump(spec, sort_keys=False))}</pre>",
          "<h2>Grid</h2>", '<table><tr><th class="l">parameter</th><th class="l">kind</th>'
                           '<th class="l">values</th></tr>']
    for a in axes:
        if a.kind == "grid":
            vals = ", ".join(a.label(v) for v in a.values)
        else:
            r = a.range
            vals = f"[{r.low:g}, {r.high:g}]" + (" (log scale)" if r.log else "") + (" (whole numbers)" if r.integer else "")
        H.append(f'<tr><td class="l"><code>{_e(a.path)}</code><br>{_e(plain(axis_label(a.path)))}</td>'
                 f'<td class="l">{a.kind}</td><td class="l">{_e(vals)}</td></tr>')
    H.append("</table>")
    H.append('<p class="note">Confidence intervals: 95 % of the mean, the percentile bootstrap for a metric '
             'whose values are all &ge; 0 (never below zero), Student t otherwise; shown for points with two '
             'trials or more.</p>')
    for m in spec["metrics"]:
        H.append(f"<h2>{_e(plain(metric_label(m)))} <small><code>{_e(m)}</code></small></h2>")
        meaning = metric_meaning(m)
        if meaning:
            H.append(f"<p>{_e(meaning[0].upper() + meaning[1:])}.</p>")
        H.append("<table><tr><th>point</th>" + "".join(f'<th class="l">{_e(a.path)}</th>' for a in axes) +
                 "<th>n</th><th>mean</th><th>std</th><th>95 % CI</th><th>CI</th><th class=\"l\">note</th></tr>")
        for p in pstats:
            s = p["stats"][m]
            ci = "—" if not math.isfinite(s.ci_low) else f"[{_fmt(s.ci_low)}, {_fmt(s.ci_high)}]"
            note = ""
            if p["n_failed"] == p["n_trials"]:
                note = f'<span class="failed">FAILED (all {p["n_trials"]})</span>: {_e(p["error"])}'
            elif p["n_failed"]:
                note = f'<span class="failed">{p["n_failed"]} of {p["n_trials"]} failed</span>: {_e(p["error"])}'
            H.append(f"<tr><td>{p['point']}</td>" +
                     "".join(f'<td class="l">{_e(a.label(p["params"][a.path]))}</td>' for a in axes) +
                     f"<td>{s.n}</td><td>{_fmt(s.mean)}</td><td>{_fmt(s.std)}</td><td>{ci}</td>"
                     f"<td>{s.method if s.n >= 2 else '—'}</td><td class=\"l\">{note}</td></tr>")
        H.append("</table>")
        const = constant_metric(m, trials)
        if const is not None:
            H.append(f"<p>Every finished trial gave {const:.6g}: no plot.</p>")
        for rel in plots.get(m, []):
            uri = data_uri(out / rel)
            if uri is None:
                H.append(f'<p><a href="{_e(rel)}">{_e(rel)}</a> ({fmt.upper()})</p>')
            else:
                H.append(f'<figure><img src="{uri}" alt="{_e(plain(metric_label(m)))}: {_e(rel)}"></figure>')
        ext = extremes(m, trials)
        if ext:
            H.append('<table><tr><th class="l">trial</th><th>value</th><th class="l">parameters</th>'
                     '<th>seed</th><th class="l">run folder / reproduce</th></tr>')
            for kind, t in zip(("lowest", "highest"), ext):
                folder = run_folder_name(kind, m, t)
                link = (f'<a href="{_e(folder)}/trajectory.png">{_e(folder)}</a><br>' if (out / folder).is_dir()
                        else "")
                params = ", ".join(f"{k} = {value_label(v)}" for k, v in t["params"].items())
                H.append(f'<tr><td class="l">{kind} (point {t["point_index"]}, replicate {t["replicate"]})</td>'
                         f'<td>{_fmt(t["metrics"][m])}</td><td class="l">{_e(params)}</td><td>{t["seed"]}</td>'
                         f'<td class="l">{link}<code>{_e(rerun_command(meta, t))}</code></td></tr>')
            H.append("</table>")
    H += markdown_block(extra_md, out)
    H.append("</body></html>")
    return "\n".join(H) + "\n"
