"""``wmr-sense study-report DIR``: rebuild a study's CSV, Parquet, report.md and plots from its store."""
from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("study-report", help="rebuild a study's results and report from its store")
    p.add_argument("dir", help="the study folder (holding study.sqlite)")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..outputs import existing_study_folder
    from ..studies.report import write_report

    out = existing_study_folder(args.dir, "DIR")
    info = write_report(out)
    print(f"{info['trials']} trials at {info['points']} points ({info['failed']} failed); "
          f"wrote {out / 'report.md'}, results.csv, results.parquet and {info['plots']} plots")
    return 0
