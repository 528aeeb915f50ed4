"""``wmr-sense`` command line.  Each subcommand is a plugin module in ``wmr_sense/commands``
that defines ``register(subparsers)``.  User mistakes print ``error: FILE:FIELD: ...`` and
exit with status 2, without a traceback."""
from __future__ import annotations

import argparse
import gc
import importlib
import os
import pkgutil
import re
import sys
import warnings

from . import __version__
from .errors import ConfigError, WmrSenseError, WmrSenseWarning


class UsageError(Exception):
    """A command line argparse refused: its usage block and the one-line message."""

    def __init__(self, usage: str, line: str):
        super().__init__(line)
        self.usage = usage
        self.line = line


class Parser(argparse.ArgumentParser):
    """argparse with the project's error form: the usage block, then one line
    ``error: <command line>:OPTION: message`` (every subparser is of this class)."""

    def error(self, message: str):
        field, _, what = message.partition(": ")
        if field.startswith("argument "):
            field = field[len("argument "):].split("/")[-1]
        elif "required" in field:
            field, what = what.split(",")[0].strip(), "required"
        elif field.startswith("unrecognized arguments"):
            field, what = what.split()[0], "unknown option or extra argument"
        else:
            field, what = "-", message
        raise UsageError(self.format_usage(), f"<command line>:{field}: {' '.join(what.split())}")


# "-0.55,0.55,0" starts like an option and argparse takes it for one (it only knows plain
# negative numbers); such a value right after an option is joined to it as "--at=-0.55,...".
_NEGATIVE_VALUE = re.compile(r"^-(\d|\.\d)")


def join_negative_values(argv: list[str]) -> list[str]:
    """``--opt -0.5,1`` -> ``--opt=-0.5,1`` for every long option followed by a value that
    starts with a negative number (``--opt=-0.5,1`` is what argparse reads unambiguously)."""
    out: list[str] = []
    for arg in argv:
        prev = out[-1] if out else ""
        if _NEGATIVE_VALUE.match(arg) and prev.startswith("--") and "=" not in prev and prev != "--":
            out[-1] = f"{prev}={arg}"
        else:
            out.append(arg)
    return out


def build_parser() -> argparse.ArgumentParser:
    from . import commands

    parser = Parser(prog="wmr-sense", description="Simulate the sensors, estimators and controllers of wheeled mobile robots in 3-D mesh worlds.")
    parser.add_argument("--version", action="version", version=f"wmr-sense {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda i: i.name):
        if info.name.startswith("_"):        # shared helpers, not a command
            continue
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        module.register(sub)
    return parser


class _ReaderMayLeave:
    """The console script's stdout when its reader may go away (``wmr-sense run ... | head``):
    once the pipe is closed, what is left goes to /dev/null and the command still finishes (and
    swaps in) its outputs, with no traceback."""

    def __init__(self, stream):
        self._stream = stream

    def _drop(self) -> None:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, self._stream.fileno())
        os.close(devnull)

    def write(self, text: str) -> int:
        try:
            return self._stream.write(text)
        except BrokenPipeError:
            self._drop()
            return len(text)

    def flush(self) -> None:
        try:
            self._stream.flush()
        except BrokenPipeError:
            self._drop()

    def __getattr__(self, name):
        return getattr(self._stream, name)


def main(argv: list[str] | None = None) -> int:
    """Run one command; ``argv`` None reads the process's own command line (the console script).
    Then the process ends with the command: every output is written and closed by the time a
    command returns, so the objects still alive are frozen out of the garbage collector
    (``gc.freeze``) and the interpreter's exit does not traverse them (about 1 s after a run)."""
    if argv is None:
        sys.stdout = _ReaderMayLeave(sys.stdout)
    code = _dispatch(argv)
    if argv is None:
        sys.stdout.flush()
        gc.freeze()
    return code


def _show_warning(message, category, filename, lineno, file=None, line=None, _default=warnings.showwarning):
    """The project's own warnings as one line ``warning: ...`` on stderr; others as Python shows them."""
    if issubclass(category, WmrSenseWarning):
        print(f"warning: {message}", file=sys.stderr if file is None else file)
    else:
        _default(message, category, filename, lineno, file, line)


def _dispatch(argv: list[str] | None) -> int:
    warnings.showwarning = _show_warning
    try:
        parser = build_parser()
    except WmrSenseError as exc:    # e.g. a system library a command module needs is missing
        print(f"error: {exc}", file=sys.stderr)
        return 2
    try:
        args = parser.parse_args(join_negative_values(sys.argv[1:] if argv is None else list(argv)))
    except UsageError as exc:
        print(exc.usage.rstrip(), file=sys.stderr)
        print(f"error: {exc.line}", file=sys.stderr)
        return 2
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
