"""T1 (Sec 13.2) on scenarios/book/t1_mrac_figure_eight.yaml, the reference that comes closest to
the book's three times (the book states none; docs/controllers.md lists the sweep): with the true
m, I the robot-frame errors settle (2 cm) in about 3 s, the adaptive law from m^ = 4, I^ = 2 a
little later (book: about 4 s), and the non-adaptive one with the same wrong model does not
settle (book: 10 s)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from wmr_sense.sim.loop import run_loop
from wmr_sense.sim.metrics import robot_frame_errors
from wmr_sense.sim.scenario import load_scenario

PATH = Path(__file__).resolve().parent.parent / "scenarios" / "book" / "t1_mrac_figure_eight.yaml"


def settle(over, tol=0.02):
    s = run_loop(load_scenario(PATH, over)).log.signals()
    t, e = s["time_s"], robot_frame_errors(s)
    bad = np.flatnonzero((np.abs(e) > tol).any(axis=1))
    late = np.abs(e[t > 12.0]).max()
    return (float(t[bad[-1] + 1]) if bad[-1] + 1 < len(t) else np.inf), late


@pytest.mark.slow
def test_t1_adaptive_against_non_adaptive_on_the_figure_eight():
    t_true, _ = settle({"controller.mass0_kg": 1.0, "controller.inertia0_kg_m2": 0.5})
    t_adapt, late_adapt = settle({})
    t_fixed, late_fixed = settle({"controller.adapt": False})
    assert 2.5 < t_true < 3.5                       # book: 3 s
    assert t_true < t_adapt < 4.5                   # book: about 4 s (measured 3.46 s)
    assert late_adapt < 0.01 and late_fixed > 0.02  # book: 10 s; here the errors stay 2-5 cm
    assert t_fixed > 2.5 * t_adapt
