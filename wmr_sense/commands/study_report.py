"""``wmr-sense study-report DIR``: rebuild a study's CSV, Parquet, report.md and plots from its store."""
from __future__ import annotations

from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser("study-report", help="rebuild a study's results and report from its store")
    p.add_argument("dir", help="the study folder (holding study.sqlite)")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..studies.report import write_report

    info = write_report(args.dir)
    out = Path(args.dir).resolve()
    print(f"{info['trials']} trials at {info['points']} points ({info['failed']} failed); "
          f"wrote {out / 'report.md'}, results.csv, results.parquet and {info['plots']} plots")
    return 0
