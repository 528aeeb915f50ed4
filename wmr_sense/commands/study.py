"""``wmr-sense study STUDY.yaml --out DIR [--workers N | --scheduler tcp://HOST:PORT | --dask-local]
[--retry-failed] [--new] [--scale K]``: run or resume a Monte-Carlo study."""
from __future__ import annotations

import re
import sys
from pathlib import Path

from ..errors import ConfigError
from ..progress import Progress, add_arguments


def register(sub) -> None:
    p = sub.add_parser("study", help="run (or resume) a seeded Monte-Carlo study and write its report")
    p.add_argument("study", help="study file (YAML, see docs/studies.md)")
    p.add_argument("--out", required=True, help="study folder: study.sqlite, results.csv/.parquet, report.md, plots/")
    runner = p.add_mutually_exclusive_group()
    runner.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on an existing Dask cluster")
    runner.add_argument("--dask-local", action="store_true", help="start a Dask LocalCluster of --workers processes")
    p.add_argument("--workers", type=int, default=None, help="worker processes (default: the number of cores)")
    p.add_argument("--retry-failed", action="store_true", help="run the stored failed trials again")
    p.add_argument("--new", action="store_true",
                   help="the study file changed: move the old store aside and start a new study")
    p.add_argument("--scale", type=int, default=1, help="multiply the seeds per point by K (resumable: adds trials)")
    add_arguments(p)
    p.set_defaults(func=run)


SCHEDULER = re.compile(r"^(tcp|tls)://(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):(\d{1,5})$")


def check_scheduler(address: str) -> None:
    """A Dask scheduler address ``tcp://HOST:PORT`` (or ``tls://``), port 1..65535."""
    m = SCHEDULER.match(address)
    if not m or not 1 <= int(m.group(3)) <= 65535:
        raise ConfigError("<command line>", "--scheduler",
                          f"expected tcp://HOST:PORT (or tls://HOST:PORT), got {address[:80]!r}")


def make_runner(args):
    from ..studies.runners import DaskRunner, LocalPool

    if args.workers is not None and args.workers < 1:
        raise ConfigError("<command line>", "--workers", "must be at least 1")
    if args.scheduler and args.workers is not None:
        raise ConfigError("<command line>", "--workers", "the workers of --scheduler are the cluster's own")
    if args.scheduler is not None:
        check_scheduler(args.scheduler)
    if args.scheduler or args.dask_local:
        return DaskRunner(args.scheduler, args.workers)
    return LocalPool(args.workers)


def run(args) -> int:
    from ..studies.execute import run_study

    from ..outputs import check_study_folder

    check_study_folder(args.out)             # before anything is said or started
    runner = make_runner(args)
    print(f"study {args.study}: running on a {runner.describe()}", file=sys.stderr)
    try:
        phases = Progress("study", quiet=args.quiet)
        res = run_study(args.study, args.out, runner, retry_failed=args.retry_failed, new=args.new,
                        scale=args.scale, progress=False if args.quiet else None, fmt=args.format, phases=phases)
    except KeyboardInterrupt:
        print("interrupted: the finished trials are stored; run the same command again to resume", file=sys.stderr)
        return 130
    out = Path(args.out).resolve()
    print(f"{res.planned} trials: {res.skipped} already stored, {res.ran} run now, {res.failed} of them failed")
    if res.failed:
        print(f"warning: {res.failed} trials failed; their errors are in {out / 'report.md'} "
              f"(rerun with --retry-failed to try them again)", file=sys.stderr)
    phases.list_files()
    return 0
