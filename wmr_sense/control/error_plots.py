"""The book's per-example figures from a run's logged signals: the tracking/parking errors in
the robot frame (x~_r, y~_r, phi~_r of (5.52), reference minus truth) and the commands over time
(Figs 13.1-13.7, 5.17); the figure is drawn by :mod:`wmr_sense.viz.error_plot`."""
from __future__ import annotations

import numpy as np

from ..geometry import wrap_angle


def robot_frame_errors(signals: dict) -> np.ndarray:
    """(N, 3) errors of the true pose against the reference, rotated into the robot frame."""
    phi = signals["true_phi"]
    dx, dy = signals["ref_x"] - signals["true_x"], signals["ref_y"] - signals["true_y"]
    c, s = np.cos(phi), np.sin(phi)
    return np.column_stack([c * dx + s * dy, -s * dx + c * dy, wrap_angle(signals["ref_phi"] - phi)])
