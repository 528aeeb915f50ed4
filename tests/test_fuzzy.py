"""The nine-rule Mamdani stage of book Sec 8.4.1 (Table 8.2) against hand-computed centres of
gravity, and its symmetries."""
from __future__ import annotations

import numpy as np
import pytest

from wmr_sense.control.fuzzy import Mamdani9, trapezoid


def test_sets_partition_the_universe():
    flc = Mamdani9(0.5)
    for x in np.linspace(-1.0, 1.0, 41):
        m = flc.memberships(x)
        assert sum(m.values()) == pytest.approx(1.0)
    assert flc.memberships(-0.75) == {"N": 1.0, "Z": 0.0, "P": 0.0}
    assert trapezoid(0.25, -0.5, 0.0, 0.0, 0.5) == pytest.approx(0.5)


def test_rule_base_is_table_8_2():
    rules = Mamdani9().rules()
    assert len(rules) == 9
    assert rules[("Z", "P")] == ("Z", "P") and rules[("P", "N")] == ("P", "N") and rules[("N", "Z")] == ("N", "Z")


def test_centre_of_gravity_by_hand():
    """v~ = 1 (P only), omega~ = 0 (Z only): u1 = the centroid of P = trap(0, 0.5, 1, 1) =
    (0.25 * 1/3 + 0.5 * 0.75) / 0.75 = 0.6111, u2 = the centroid of Z = 0.  v~ = 0.25 (Z and P at
    0.5): the clipped union is a ramp from -0.5 to -0.25 and a plateau to 1: COG = 0.31061."""
    flc = Mamdani9(0.5, grid=4001)
    u1, u2 = flc(1.0, 0.0)
    assert u1 == pytest.approx(0.61111, abs=2e-4) and u2 == pytest.approx(0.0, abs=1e-12)
    u1, _ = flc(0.25, 0.0)
    assert u1 == pytest.approx(0.213542 / 0.6875, abs=2e-4)


def test_surface_is_odd_monotone_and_saturates():
    flc = Mamdani9()
    assert flc(0.0, 0.0) == (0.0, 0.0)
    for a, b in ((0.3, -0.7), (0.9, 0.2), (-0.1, 0.55)):
        u = np.array(flc(a, b))
        assert np.allclose(np.array(flc(-a, -b)), -u, atol=1e-12)
    u1 = [flc(x, 0.0)[0] for x in np.linspace(-1.5, 1.5, 61)]
    assert np.all(np.diff(u1) >= -1e-12)
    assert flc(5.0, 0.0) == flc(1.0, 0.0)          # inputs clipped to the universe


@pytest.mark.slow
def test_t11_fuzzy_tracker_settles_x_as_the_book_and_tracks_like_the_proxy():
    """T11 (Sec 13.15): x~ settles (5 mm) near the book's 0.5 s (0.62 s measured); the lateral
    error is set by the kinematic stage (8.18), so the fuzzy run and the C2 backstepping proxy
    have the same y~ (within 5 mm) and neither settles y~ by the book's 1.0 s."""
    from pathlib import Path

    from wmr_sense.sim.loop import run_loop
    from wmr_sense.sim.metrics import robot_frame_errors
    from wmr_sense.sim.scenario import load_scenario

    book = Path(__file__).resolve().parent.parent / "scenarios" / "book"
    out = {}
    for name in ("t11_fuzzy", "t11_backstepping_proxy"):
        s = run_loop(load_scenario(book / f"{name}.yaml", {"duration_s": 4.0})).log.signals()
        out[name] = (s["time_s"], robot_frame_errors(s))
    t, e = out["t11_fuzzy"]
    bad = np.flatnonzero(np.abs(e[:, 0]) > 0.005)
    assert 0.3 < t[bad[-1] + 1] < 0.7
    assert np.abs(e[:, 1] - out["t11_backstepping_proxy"][1][:, 1]).max() < 0.005
    assert np.abs(e[t > 1.0, 1]).max() > 0.05
