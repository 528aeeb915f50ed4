"""The lean study path: the chi-square quantiles the filters and metrics use come without
scipy.stats (same bits), and a trial's imports leave out plotting and recording libraries."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from scipy.stats import chi2

from wmr_sense.estimators.gating import chi2_quantile, chi2_threshold
from wmr_sense.estimators.metrics import chi2_band


@pytest.mark.parametrize("dof", [1, 2, 3, 4, 6, 24, 361, 1083, 2.5])
def test_chi2_quantile_is_scipy_stats_bit_for_bit(dof):
    for p in (0.0, 1e-9, 0.0005, 0.025, 0.5, 0.95, 0.975, 0.99, 0.9999, 1.0):
        assert chi2_quantile(p, dof) == float(chi2.ppf(p, dof))
    assert chi2_threshold(0.99, 3) == float(chi2.ppf(0.99, 3))
    lo, hi = chi2_band(3, 0.95, runs=5)
    assert (lo, hi) == (float(chi2.ppf(0.025, 15) / 5), float(chi2.ppf(0.975, 15) / 5))


def test_trial_imports_leave_out_plots_and_recordings_and_load_the_cast_loops():
    """What a study worker forks with: no plotting or recording libraries, and World.cast's
    compiled loops already loaded (a worker's first tick does not pay Numba's start-up)."""
    code = ("import sys, wmr_sense.studies.warm, wmr_sense.studies.trial\n"
            "from wmr_sense.world import kernels\n"
            "print(len(kernels.pack_rays.signatures), len(kernels.unpack_hits.signatures))\n"
            "print(' '.join(m for m in ('matplotlib', 'rerun') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    lines = out.splitlines()
    assert lines[0].split() == ["1", "1"]
    assert lines[1:] == [] or lines[1].split() == []
