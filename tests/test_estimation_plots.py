"""The estimation figures are written and the covariance ellipse has the right geometry."""
import numpy as np
import pytest

from estimation_helpers import toy_run
from wmr_sense.viz.estimation_plots import covariance_ellipse, write_estimation_plots


def test_ellipse_axes_and_angle():
    cov = np.array([[4.0, 0.0], [0.0, 1.0]])
    e = covariance_ellipse((0, 0), cov, 2.0)
    assert e.width == pytest.approx(8.0) and e.height == pytest.approx(4.0) and abs(e.angle) % 180 == pytest.approx(0.0)
    R = np.array([[np.cos(0.5), -np.sin(0.5)], [np.sin(0.5), np.cos(0.5)]])
    e = covariance_ellipse((0, 0), R @ cov @ R.T, 1.0)
    assert np.radians(e.angle) % np.pi == pytest.approx(0.5)


def test_figures_are_written(tmp_path):
    T, X, E, P, reports, _ = toy_run(None, seed=1, steps=200)
    sig = {"time_s": T}
    names = [("xx", 0, 0), ("xy", 0, 1), ("xphi", 0, 2), ("yy", 1, 1), ("yphi", 1, 2), ("phiphi", 2, 2)]
    for i, c in enumerate(("x", "y", "phi")):
        sig[f"true_{c}"], sig[f"est_{c}"] = X[:, i], E[:, i]
    for n, i, j in names:
        sig[f"est_cov_{n}"] = P[:, i, j]
    paths = write_estimation_plots(tmp_path, sig, reports, title="toy")
    assert [p.name for p in paths] == ["estimate_trajectory.png", "estimate_errors.png", "estimate_consistency.png"]
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000
