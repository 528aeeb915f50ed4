"""Command-line values shared by the commands: numbers, poses and sizes, each checked with a
one-line ``<command line>:OPTION: ...`` error (not a command: the CLI skips ``_`` modules)."""
from __future__ import annotations

import math

from ..errors import ConfigError

CLI = "<command line>"


def numbers(text: str, n: int, option: str, what: str = "") -> list[float]:
    """``n`` finite comma-separated numbers."""
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        vals = []
    if len(vals) != n or not all(math.isfinite(v) for v in vals):
        raise ConfigError(CLI, option, f"expected {what or f'{n} comma-separated numbers'}, got {text[:80]!r}")
    return vals


def pose(text: str, option: str = "--at") -> tuple[float, float, float]:
    """``X,Y,YAW_DEG``: metres, metres, degrees."""
    x, y, yaw = numbers(text, 3, option, "X,Y,YAW (three numbers, yaw in degrees)")
    return x, y, yaw


def in_range(value: float, option: str, lo: float, hi: float, unit: str = "") -> float:
    """A finite number within [lo, hi]."""
    if not (math.isfinite(value) and lo <= value <= hi):
        raise ConfigError(CLI, option, f"must be a number from {lo:g} to {hi:g}{unit}, got {value:g}")
    return value


def whole_in_range(value: int, option: str, lo: int, hi: int) -> int:
    if not lo <= value <= hi:
        raise ConfigError(CLI, option, f"must be a whole number from {lo} to {hi}, got {value}")
    return value


def size(text: str, option: str, largest: int) -> tuple[int, int]:
    """``WxH`` in pixels, each side 1..``largest``."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise ConfigError(CLI, option, f"expected WxH, e.g. 640x480, got {text[:80]!r}") from None
    if not (1 <= w <= largest and 1 <= h <= largest):
        raise ConfigError(CLI, option, f"each side must be 1..{largest} pixels, got {w}x{h}")
    return w, h


def figure_path(text: str, option: str, fmt: str | None):
    """The checked path of a figure file: ``.png``, ``.svg`` or ``.pdf``; with ``--format``
    the suffix must agree with it."""
    from ..outputs import FIGURE_SUFFIXES, check_file

    p = check_file(text, option, FIGURE_SUFFIXES)
    if fmt is not None and p.suffix.lower() != "." + fmt:
        raise ConfigError(CLI, "--format", f"{fmt} does not match {option} {p.name} (give a .{fmt} file)")
    return p
