"""Row-wise NIS gating (NISGate.check_rows): each row's NIS against the chi-square(1) quantile of
the gate's probability, accepted when at most the quantile and finite, every row counted.

Truths: the chi-square(1) quantile in closed form, (Phi^-1((1 + p) / 2))^2 with the normal
quantile of the standard library; the rule exactly at the threshold (the threshold itself passes,
the next float above fails); the counts a row-by-row use of NISGate.check (the whole-reading
gate, tested on its own) gives for the same values."""
from __future__ import annotations

import math
from statistics import NormalDist

import numpy as np
import pytest

from wmr_sense.estimators.gating import NISGate


def chi2_1(p: float) -> float:
    return NormalDist().inv_cdf((1.0 + p) / 2.0) ** 2


@pytest.mark.parametrize("p", [0.99, 0.9, 0.5])
def test_each_row_against_the_chi_square_1_quantile_exactly_at_its_edge(p):
    gate = NISGate(p)
    thr = gate.threshold(1)
    assert thr == pytest.approx(chi2_1(p), rel=1e-12)
    values = np.array([0.0, thr, np.nextafter(thr, np.inf), 0.5 * thr, 3.0 * thr, np.nextafter(thr, 0.0)])
    ok = gate.check_rows("laser", values)
    assert ok.dtype == bool and ok.shape == values.shape
    np.testing.assert_array_equal(ok, [True, True, False, True, False, True])
    assert gate.counts() == {"laser": {"accepted": 4, "rejected": 2}}


def test_rows_count_as_the_whole_reading_gate_counts_them_one_by_one():
    rng = np.random.default_rng(3)
    values = rng.chisquare(1, size=200) * 1.3
    values[[4, 17]] = [np.nan, np.inf]
    rows, single = NISGate(0.95), NISGate(0.95)
    ok = rows.check_rows("scan", values)
    expected = [single.check("scan", float(v), 1) for v in values]
    np.testing.assert_array_equal(ok, expected)
    assert rows.counts() == single.counts()
    assert 0 < rows.accepted["scan"] < 200 and rows.rejected["scan"] == 200 - rows.accepted["scan"]


def test_counts_accumulate_per_sensor_over_readings():
    gate = NISGate(0.99)
    thr = gate.threshold(1)
    gate.check_rows("a", [1.0, 2.0, 10.0])               # 2 accepted, 1 rejected
    gate.check_rows("a", [0.5, 20.0, 30.0, thr])         # 2 more of each
    gate.check_rows("b", [7.0])                          # above 6.63: rejected only
    gate.check_rows("c", [0.1, 0.2])                     # accepted only
    gate.check("a", 1.0, 3)                              # the whole-reading gate adds to the same book
    assert gate.counts() == {"a": {"accepted": 5, "rejected": 3}, "b": {"accepted": 0, "rejected": 1},
                             "c": {"accepted": 2, "rejected": 0}}
    # a book is opened only by a count: "b" never had an accepted row, "c" never a rejected one
    assert "b" not in gate.accepted and "c" not in gate.rejected


def test_no_rows_count_nothing():
    gate = NISGate(0.99)
    ok = gate.check_rows("empty", np.array([]))
    assert ok.shape == (0,) and gate.counts() == {}


def test_non_finite_rows_fail_even_an_open_gate():
    """As NISGate.check: a NaN or infinite NIS never passes, whatever the threshold (an open gate
    has an infinite one, and inf <= inf)."""
    for gate in (NISGate(None), NISGate(1.0), NISGate(0.99)):
        ok = gate.check_rows("s", [np.nan, np.inf, -np.inf, 1e300 if gate.threshold(1) == math.inf else 1.0, 0.0])
        np.testing.assert_array_equal(ok, [False, False, False, True, True])
        assert gate.counts() == {"s": {"accepted": 2, "rejected": 3}}


def test_integer_and_list_rows_are_read_as_numbers():
    gate = NISGate(0.99)
    np.testing.assert_array_equal(gate.check_rows("s", [0, 6, 7, 100]), [True, True, False, False])
    assert gate.counts() == {"s": {"accepted": 2, "rejected": 2}}


def test_single_precision_rows_are_compared_in_double():
    """A float32 NIS is the number it stores: at p = 0.99 the float32 nearest the quantile lies
    above it (6.63489675... > 6.63489660...), so that row fails as NISGate.check fails it; compared
    in float32 (the quantile rounded to the row's precision) it would pass."""
    gate = NISGate(0.99)
    thr = gate.threshold(1)
    above = np.float32(thr)
    assert float(above) > thr                            # the case the test needs
    below = np.nextafter(above, np.float32(0.0))
    assert float(below) <= thr
    ok = gate.check_rows("s", np.array([above, below], dtype=np.float32))
    np.testing.assert_array_equal(ok, [False, True])
    assert NISGate(0.99).check("s", float(above), 1) is False
