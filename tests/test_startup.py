"""Start-up and exit: what a run imports before its first tick, the EKF's update without the
filterpy object (the same bits), and the console script's exit without the garbage collector."""
from __future__ import annotations

import gc
import subprocess
import sys

import numpy as np
import pytest
from filterpy.kalman import ExtendedKalmanFilter

from wmr_sense import cli
from wmr_sense.estimators.ekf import EKFCore
from wmr_sense.estimators.localization import Innovation
from wmr_sense.geometry import wrap_angle

from conftest import ROOT


def test_first_tick_of_the_default_scenario_imports_no_scipy_stats_filterpy_kalman_or_pyarrow():
    """filterpy's Kalman package imports scipy.stats (seconds per process): neither is needed
    before (or during) the first tick of an EKF run; pyarrow only when a log is written."""
    code = ("import sys\n"
            "from wmr_sense.sim.loop import run_loop\n"
            "from wmr_sense.sim.scenario import load_scenario\n"
            f"run_loop(load_scenario({str(ROOT / 'scenarios/default.yaml')!r}, {{'duration_s': 0.05}}))\n"
            "print(' '.join(m for m in ('scipy.stats', 'filterpy.kalman', 'pyarrow', 'matplotlib', 'rerun') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT).stdout
    assert out.split() == []


class _Model:
    """A range-bearing-like measurement with an angular second component."""

    def __init__(self, H, zhat, R):
        self._H, self._zhat, self._R = H, zhat, R

    def h(self, x):
        return self._zhat

    def H(self, x):
        return self._H

    def R(self, x=None):
        return self._R

    @staticmethod
    def residual(a, b):
        r = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
        r[-1] = wrap_angle(r[-1])
        return r


@pytest.mark.parametrize("n,m", [(3, 1), (3, 2), (7, 2)])
def test_ekf_correct_is_filterpys_update_bit_for_bit(n, m):
    rng = np.random.default_rng(n * 10 + m)
    for _ in range(50):
        A = rng.normal(size=(n, n))
        P = A @ A.T + 0.1 * np.eye(n)
        x = rng.normal(size=n) * 3.0
        H, zhat = rng.normal(size=(m, n)), rng.normal(size=m) * 3.0
        B = rng.normal(size=(m, m))
        R = B @ B.T + 0.01 * np.eye(m)
        z = rng.normal(size=m) * 3.0
        angular = np.zeros(n, dtype=bool)
        angular[2] = True
        core = EKFCore(x, P, angular)
        core.correct(z, _Model(H, zhat, R), Innovation(None, None, (zhat, H, R)))
        ref = ExtendedKalmanFilter(dim_x=n, dim_z=1)
        ref.x, ref.P = x.copy(), 0.5 * (P + P.T)
        ref.update(z, lambda _x: H, lambda _x: zhat, R=R, residual=_Model.residual)
        x_ref = np.where(angular, wrap_angle(ref.x), ref.x)
        assert core.x.tobytes() == x_ref.tobytes()
        assert core.P.tobytes() == (0.5 * (ref.P + ref.P.T)).tobytes()


def test_console_script_freezes_the_garbage_collector_after_its_command(monkeypatch, capsys):
    """With the process's own command line (argv None) the command's objects are frozen before
    the process exits; a caller that passes argv (a test, a program) keeps its collector."""
    assert gc.get_freeze_count() == 0
    try:
        assert cli.main(["validate", str(ROOT / "scenarios/default.yaml")]) == 0
        assert gc.get_freeze_count() == 0
        monkeypatch.setattr(sys, "argv", ["wmr-sense", "validate", str(ROOT / "scenarios/default.yaml")])
        assert cli.main() == 0
        assert gc.get_freeze_count() > 0
    finally:
        gc.unfreeze()
    assert "ok:" in capsys.readouterr().out


def test_the_warm_up_module_loads_the_range_loops_and_leaves_what_it_loaded_frozen():
    """What a study worker forks with: the range sensors' compiled loops loaded, and out of the
    collector's sight (its full collections skip the simulator's ~2e5 long-lived objects)."""
    code = ("import gc, wmr_sense.studies.warm\nfrom wmr_sense.sensors import kernels\n"
            "print(gc.get_freeze_count(), len(kernels.echo_phase.signatures), len(kernels.scan_rays.signatures))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT).stdout
    frozen, echo, scan = (int(v) for v in out.split())
    assert frozen > 100_000 and echo == 1 and scan == 1
