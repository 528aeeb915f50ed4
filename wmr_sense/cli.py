"""``wmr-sense`` command line.  Each subcommand is a plugin module in ``wmr_sense/commands``
that defines ``register(subparsers)``.  User mistakes print ``error: FILE:FIELD: ...`` and
exit with status 2, without a traceback."""
from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

from . import __version__
from .errors import ConfigError, WmrSenseError


def build_parser() -> argparse.ArgumentParser:
    from . import commands

    parser = argparse.ArgumentParser(prog="wmr-sense", description="Simulate the sensors, estimators and controllers of wheeled mobile robots in 3-D mesh worlds.")
    parser.add_argument("--version", action="version", version=f"wmr-sense {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda i: i.name):
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except ConfigError as exc:
        print(f"error: {exc.line()}", file=sys.stderr)
        return 2
    except WmrSenseError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
