"""One look for every figure the project writes.

- **Palette**: Okabe & Ito's eight colours, distinguishable with the common colour-vision
  deficiencies (Okabe, Ito, *Color Universal Design*, 2008); sequential maps are ``cividis``
  (designed for them) and the binary fix / no-fix map uses blue / orange, never red / green.
- **Series colours** are fixed per role (truth, estimate, reference, bounds, ...) so that one
  quantity has one colour in every panel and every figure; named series that are not roles
  (sensors, controllers) get colours in order of first appearance from :class:`SeriesColours`.
- **Labels** carry units, ``"x error (m)"``, with math-text symbols (``$\\tilde x_r$``).
- **Titles** say what is shown and for which scenario and seed (:func:`title`).
- **Formats**: PNG (raster, the default), SVG and PDF (vector); every file carries the
  ``wmr-sense VERSION`` software mark so the output gate (:mod:`wmr_sense.outputs`) recognises it.

matplotlib is imported here, so only the plotting modules import this module.
"""
from __future__ import annotations

import io
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..outputs import SOFTWARE, write_file  # noqa: E402

#: Okabe-Ito colours by name.
OKABE_ITO = {"black": "#000000", "orange": "#E69F00", "sky_blue": "#56B4E9", "green": "#009E73",
             "yellow": "#F0E442", "blue": "#0072B2", "vermillion": "#D55E00", "purple": "#CC79A7"}

#: The cycle for named series (black is kept for the robot and rejections; yellow last: weak on white).
CYCLE = [OKABE_ITO[k] for k in ("blue", "orange", "green", "vermillion", "purple", "sky_blue", "yellow")]

#: One colour per role, the same in every figure.
ROLE = {"truth": OKABE_ITO["blue"], "estimate": OKABE_ITO["vermillion"], "reference": OKABE_ITO["green"],
        "bound": OKABE_ITO["purple"], "band": OKABE_ITO["green"], "ellipse": OKABE_ITO["orange"],
        "rejected": OKABE_ITO["black"], "beacon": OKABE_ITO["purple"], "landmark": OKABE_ITO["orange"],
        "world": "0.35", "failed": OKABE_ITO["vermillion"], "command": OKABE_ITO["black"]}

#: Colour maps: sequential (colour-vision safe) and the two-valued one (no fix / fix).
SEQUENTIAL = "cividis"
BINARY = (OKABE_ITO["orange"], OKABE_ITO["blue"])

FORMATS = ("png", "svg", "pdf")

RC = {"axes.prop_cycle": matplotlib.cycler(color=CYCLE), "axes.grid": True, "grid.alpha": 0.3,
      "axes.titlesize": 10, "axes.labelsize": 9, "legend.fontsize": 8, "xtick.labelsize": 8,
      "ytick.labelsize": 8, "figure.dpi": 110, "savefig.dpi": 110, "image.cmap": SEQUENTIAL,
      "legend.framealpha": 0.85, "svg.fonttype": "none", "pdf.fonttype": 42}

plt.rcParams.update(RC)


class SeriesColours:
    """Colour per series name, assigned in order of first use and then kept: pass one instance
    to every panel of a figure (or every figure of a report) and a series keeps its colour."""

    def __init__(self, names=()):
        self._map: dict[str, str] = {}
        for n in names:
            self[n]

    def __getitem__(self, name: str) -> str:
        if name not in self._map:
            self._map[name] = CYCLE[len(self._map) % len(CYCLE)]
        return self._map[name]


def title(what: str, scenario: str | None = None, seed: int | None = None) -> str:
    """``"what - scenario, seed N"`` (the parts given)."""
    tail = ", ".join(p for p in (scenario, None if seed is None else f"seed {seed}") if p)
    return f"{what} - {tail}" if tail else what


def check_format(fmt: str) -> str:
    if fmt not in FORMATS:
        raise ValueError(f"format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    return fmt


def _metadata(fmt: str) -> dict:
    return {"png": {"Software": SOFTWARE}, "svg": {"Creator": SOFTWARE}, "pdf": {"Creator": SOFTWARE}}[fmt]


def figure_bytes(fig, fmt: str = "png") -> bytes:
    """The figure in ``fmt`` with the software mark (the figure is closed)."""
    buf = io.BytesIO()
    try:
        fig.savefig(buf, format=check_format(fmt), metadata=_metadata(fmt))
    finally:
        plt.close(fig)
    return buf.getvalue()


def with_format(path, fmt: str) -> Path:
    """``path`` with the suffix of ``fmt`` (``errors.png`` -> ``errors.svg``)."""
    return Path(path).with_suffix("." + check_format(fmt))


def save(fig, path, fmt: str | None = None, option: str = "--format") -> Path:
    """Write ``fig`` whole (temporary name, then renamed) as ``fmt`` (default: from the
    suffix of ``path``; with ``fmt`` the suffix is replaced).  Returns the path written."""
    path = Path(path)
    fmt = fmt or path.suffix.lstrip(".").lower() or "png"
    path = with_format(path, fmt)
    return write_file(path, figure_bytes(fig, fmt), option)


__all__ = ["BINARY", "CYCLE", "FORMATS", "OKABE_ITO", "ROLE", "SEQUENTIAL", "SeriesColours", "figure_bytes",
           "save", "title", "with_format"]
