"""The report's confidence intervals for metrics that cannot be negative: the percentile
bootstrap stays inside the values (never below zero) where Student t does not, the exact
enumeration is the bootstrap distribution, and drawn resamples agree with it."""
import itertools
import statistics

import numpy as np
import pytest

from wmr_sense.studies import stats
from wmr_sense.studies.stats import bootstrap_means, summarize


def test_a_skewed_positive_metric_gets_an_interval_above_zero():
    x = [0.01, 0.012, 0.011, 0.4]                 # three good runs and one bad: a heading RMSE
    t = summarize(x)
    assert t.method == "t" and t.ci_low < 0.0      # the t interval reaches below zero
    b = summarize(x, method=None)
    assert b.method == "bootstrap" and min(x) <= b.ci_low < b.mean < b.ci_high <= max(x)
    assert summarize([-1.0, 2.0, 3.0], method=None).method == "t"        # a metric that may be negative


def test_exact_enumeration_is_every_resample_once():
    x = np.array([1.0, 2.0, 7.0])
    means = np.sort(bootstrap_means(x))
    want = sorted(statistics.fmean(r) for r in itertools.product(x.tolist(), repeat=3))
    assert len(means) == 27 and np.allclose(means, want)


def test_drawn_resamples_agree_with_the_exact_interval(monkeypatch):
    x = [0.2, 0.5, 0.9, 1.4, 0.3]
    exact = summarize(x, method="bootstrap")
    monkeypatch.setattr(stats, "EXACT_LIMIT", 0)         # force the drawn resamples
    drawn = summarize(x, method="bootstrap")
    assert drawn.ci_low == pytest.approx(exact.ci_low, abs=0.02) and drawn.ci_high == pytest.approx(exact.ci_high, abs=0.02)
    assert summarize(x, method="bootstrap") == drawn       # the fixed seed: the same every time
