"""Headline metrics of a run, computed from its log (tracking and estimation errors)."""
from __future__ import annotations

import numpy as np

from ..geometry import wrap_angle


def _rms(a: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(a)))) if a.size else float("nan")


def robot_frame_errors(signals: dict) -> np.ndarray:
    """(N, 3) errors of the true pose against the reference, rotated into the robot frame: the
    tracking/parking errors x~_r, y~_r, phi~_r of (5.52) (reference minus truth), as the book's
    per-example figures plot them (Figs 13.1-13.7, 5.17; drawn by ``wmr_sense.viz.error_plot``)."""
    phi = signals["true_phi"]
    dx, dy = signals["ref_x"] - signals["true_x"], signals["ref_y"] - signals["true_y"]
    c, s = np.cos(phi), np.sin(phi)
    return np.column_stack([c * dx + s * dy, -s * dx + c * dy, wrap_angle(signals["ref_phi"] - phi)])


def run_metrics(signals: dict, estimator_is_truth: bool) -> dict:
    """Tracking error (truth vs reference) and estimation error (estimate vs truth)."""
    t = signals["time_s"]
    if t.size == 0:
        return {}
    tx, ty, tphi = signals["true_x"], signals["true_y"], signals["true_phi"]
    track = np.hypot(tx - signals["ref_x"], ty - signals["ref_y"])
    track_h = wrap_angle(tphi - signals["ref_phi"])
    steps = np.hypot(np.diff(tx), np.diff(ty))
    out = {
        "tracking_rms_m": _rms(track),
        "tracking_final_m": float(track[-1]),
        "tracking_max_m": float(np.max(track)),
        "tracking_heading_rms_rad": _rms(track_h),
        "path_length_m": float(np.sum(steps)),
        "final_pose": [float(tx[-1]), float(ty[-1]), float(tphi[-1])],
    }
    if not estimator_is_truth:
        ex = np.hypot(signals["est_x"] - tx, signals["est_y"] - ty)
        eh = wrap_angle(signals["est_phi"] - tphi)
        out.update({
            "position_rmse_m": _rms(ex),
            "heading_rmse_rad": _rms(eh),
            "position_error_final_m": float(ex[-1]),
            "position_error_max_m": float(np.max(ex)),
        })
    return out
