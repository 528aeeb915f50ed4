"""How much to magnify a covariance ellipse so that it shows, and how to state its true size;
shared by the plots and the rerun recording (pure NumPy)."""
from __future__ import annotations

import numpy as np

#: Magnifications an ellipse may be drawn at (1-2-5 steps).
MAGNIFICATIONS = (1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000)
#: Share of the scene the (median) ellipse's semi-major axis is drawn at, at least.
VISIBLE_SHARE = 0.03


def magnification(semi_major_m, scene_m: float, share: float = VISIBLE_SHARE) -> int:
    """The smallest 1-2-5 factor that draws the median of ``semi_major_m`` (a length or an
    array of them) at least ``share`` of ``scene_m`` (1 when it already is)."""
    a = np.asarray(semi_major_m, dtype=float).reshape(-1)
    a = float(np.median(a)) if a.size else 0.0
    if not a > 0.0:
        return 1
    for k in MAGNIFICATIONS:
        if k * a >= share * scene_m:
            return k
    return MAGNIFICATIONS[-1]


def length_text(m: float) -> str:
    """``"1.3 cm"`` below a metre, ``"2.5 m"`` above."""
    return f"{m * 100:.2g} cm" if m < 1.0 else f"{m:.3g} m"
