"""``wmr-sense study-report DIR [--runs] [--format png|svg|pdf]``: rebuild a study's CSV, Parquet,
report.md, report.html and plots from its store; ``--runs`` also runs the best and worst trial of
every metric again into ``runs/`` (plots and recording), linked from report.html."""
from __future__ import annotations

from ..progress import Progress, add_arguments


def register(sub) -> None:
    p = sub.add_parser("study-report", help="rebuild a study's results and report (Markdown and HTML) from its store")
    p.add_argument("dir", help="the study folder (holding study.sqlite)")
    p.add_argument("--runs", action="store_true",
                   help="also run the lowest- and highest-valued trial of each metric again into runs/ "
                        "(same seed: the same run; plots and recording), linked from report.html")
    add_arguments(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from ..outputs import existing_study_folder
    from ..studies.report import write_report

    out = existing_study_folder(args.dir, "DIR")
    progress = Progress("study-report", quiet=args.quiet)
    info = write_report(out, args.format, progress, runs=args.runs)
    print(f"{info['trials']} trials at {info['points']} points ({info['failed']} failed); {info['plots']} plots")
    progress.wrote(info["files"])
    progress.list_files()
    return 0
