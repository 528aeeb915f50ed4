"""What a command is doing, on stderr: its phases (loading, simulating, writing plots, writing
the recording, ...) and, at the end, every file it wrote (on stdout).

- On a terminal a phase is a status line (``run: writing plots ...``, replaced by
  ``run: writing plots 2.3 s`` when it ends) or, when the phase knows its total, a tqdm bar.
- When stderr is not a terminal (piped, a log file, CI) each phase is one line with its
  duration, written when the next phase starts (or the command lists its files), so a log shows
  where a slow command spent its time without bar redraws, and a command that stops at a bad
  input right after loading prints only its one ``error:`` line.
- ``quiet`` silences the phases; the list of written files is still printed.

Nothing heavy is imported here (tqdm only when a bar is drawn), so the trial path of a study may
use it.
"""
from __future__ import annotations

import sys
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Callable, Iterable, Iterator


class Progress:
    """One command's phases and the files it wrote."""

    def __init__(self, command: str, quiet: bool = False, stream=None):
        self.command = command
        self.quiet = quiet
        self.stream = sys.stderr if stream is None else stream
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.files: list[Path] = []
        self.phases: list[tuple[str, float]] = []          # (name, seconds), for tests and summaries
        self._pending = ""                                   # a piped phase's line, written at the next phase

    def _flush(self) -> None:
        if self._pending:
            self.stream.write(self._pending)
            self.stream.flush()
            self._pending = ""

    @contextmanager
    def phase(self, name: str, total: float | None = None) -> Iterator[Callable[[float], None]]:
        """A phase; yields ``update(fraction)`` (0..1), which draws a bar on a terminal when the
        phase has a ``total`` (its units: ``total`` 100 is a percentage bar) and does nothing
        otherwise."""
        start = time.perf_counter()
        bar = None
        self._flush()
        if not self.quiet:
            if self.tty and total is not None:
                from tqdm import tqdm

                bar = tqdm(total=100, desc=f"{self.command}: {name}", unit="%", file=self.stream, leave=False,
                           bar_format="{l_bar}{bar}| {n_fmt}% [{elapsed}<{remaining}]")
            elif self.tty:
                self.stream.write(f"\r\x1b[K{self.command}: {name} ...")
                self.stream.flush()

        def update(fraction: float) -> None:
            if bar is not None:
                bar.update(int(max(0.0, min(1.0, fraction)) * 100) - bar.n)

        ok = False
        try:
            yield update
            ok = True
        finally:
            took = time.perf_counter() - start
            if bar is not None:
                bar.close()
            if not self.quiet and self.tty:
                self.stream.write(f"\r\x1b[K{self.command}: {name} {took:.1f} s\n" if ok else "\r\x1b[K")
                self.stream.flush()
            elif not self.quiet and ok:
                self._pending = f"{self.command}: {name} {took:.1f} s\n"
            if ok:
                self.phases.append((name, took))

    def wrote(self, paths: Path | str | Iterable[Path | str]) -> None:
        """Record files (or folders) the command wrote."""
        if isinstance(paths, (str, Path)):
            paths = [paths]
        self.files.extend(Path(p) for p in paths)

    def list_files(self, out=None) -> None:
        """Print every file recorded, one a line, after a count (stdout by default)."""
        self._flush()
        out = sys.stdout if out is None else out
        if not self.files:
            return
        out.write(f"wrote {len(self.files)} file{'s' if len(self.files) != 1 else ''}:\n")
        for p in self.files:
            out.write(f"  {p}\n")
        out.flush()


def files_in(folder: Path) -> list[Path]:
    """Every file under an output folder (hidden ones left out), sorted."""
    folder = Path(folder)
    return sorted(p for p in folder.rglob("*") if p.is_file() and not any(part.startswith(".")
                                                                           for part in p.relative_to(folder).parts))


def add_arguments(p, plots: bool = True) -> None:
    """``--quiet`` (and, for commands that plot, ``--format``) on a command's parser."""
    p.add_argument("--quiet", action="store_true", help="no progress (phases) on stderr")
    if plots:
        p.add_argument("--format", default="png", choices=("png", "svg", "pdf"),
                       help="format of the plots: png (default), svg or pdf")


__all__ = ["Progress", "add_arguments", "files_in"]
