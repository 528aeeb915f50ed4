"""``wmr-sense export-bag RUN_DIR --out run.mcap [--format mcap|rosbag2]``: a run's logs as a ROS 2
bag of standard messages (see :mod:`wmr_sense.interop.bag`)."""
from __future__ import annotations

from pathlib import Path

from ..errors import ConfigError
from ..progress import Progress, add_arguments, files_in

CLI = "<command line>"
MCAP_MARK = b"software: wmr-sense"


def register(sub) -> None:
    p = sub.add_parser("export-bag", help="write a run's readings, poses and frames as a ROS 2 bag (MCAP or sqlite3)")
    p.add_argument("run_dir", metavar="RUN_DIR", help="a folder 'wmr-sense run' wrote")
    p.add_argument("--out", required=True, help="the bag: a .mcap file, or a folder with --format rosbag2")
    p.add_argument("--format", choices=("mcap", "rosbag2"), default="mcap",
                   help="mcap: one .mcap file (default); rosbag2: a rosbag2 folder with sqlite3 storage")
    add_arguments(p, plots=False)
    p.set_defaults(func=run)


def is_our_mcap(path: Path) -> bool:
    """An MCAP file whose rosbag2 metadata (kept near its end) names wmr-sense as its writer."""
    try:
        with open(path, "rb") as f:
            if f.read(8) != b"\x89MCAP0\r\n":
                return False
            f.seek(0, 2)
            size = f.tell()
            f.seek(max(0, size - (1 << 20)))
            return MCAP_MARK in f.read()
    except OSError:
        return False


def bag_format(path) -> str:
    """``run --bag``: a .mcap name is one MCAP file, any other a rosbag2 folder (sqlite3)."""
    return "mcap" if str(path).lower().endswith(".mcap") else "rosbag2"


def check_bag_target(out, fmt: str, option: str = "--out") -> Path:
    """The resolved bag path the command may (re)place, or OutputError (nothing is written)."""
    from ..outputs import check_folder, check_marked_file

    if fmt == "mcap":
        return check_marked_file(out, option, (".mcap",), is_our_mcap, "an MCAP file")
    return check_folder(out, option)


def export(run_dir, out, fmt: str, option: str = "--out") -> dict:
    """Check everything, then write the bag; returns the writer's report."""
    from ..interop.bag import remove_scratch, scratch_folder, write_bag, write_bag_file
    from ..interop.run_folder import read_run_folder
    from ..outputs import install_file, replacing_folder

    target = check_bag_target(out, fmt, option)
    run = read_run_folder(run_dir)
    if fmt == "mcap":
        scratch = scratch_folder(target)
        try:
            src, report = write_bag_file(run, scratch, "mcap")
            install_file(src, target, option)
        finally:
            remove_scratch(scratch)
    else:
        with replacing_folder(target, "export-bag", option) as tmp:
            inner = tmp / target.name
            report = write_bag(run, inner, "sqlite3")
            for f in inner.iterdir():
                f.rename(tmp / f.name)
            inner.rmdir()
    report["path"] = target
    return report


def print_report(report: dict) -> None:
    topics = report["topics"]
    print(f"wrote {report['path']}: {sum(topics.values())} messages on {len(topics)} topics")
    for topic, n in sorted(topics.items()):
        print(f"  {topic}: {n}")
    for item in report["not_exported"]:
        print(f"not exported (no standard ROS message): {item}")


def run(args) -> int:
    if not Path(args.run_dir).is_dir():
        raise ConfigError(args.run_dir, "RUN_DIR", "no such folder (give a folder 'wmr-sense run' wrote)")
    progress = Progress("export-bag", args.quiet)
    with progress.phase(f"reading {args.run_dir} and writing the bag"):
        report = export(args.run_dir, args.out, args.format)
    print_report(report)
    path = Path(report["path"])
    progress.wrote(files_in(path) if path.is_dir() else [path])
    progress.list_files()
    return 0
