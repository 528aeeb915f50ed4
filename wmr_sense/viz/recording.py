"""``recording.rrd``: a rerun recording of the world meshes and the robot over time."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import rerun as rr


def _rgba(color) -> list[int]:
    return [int(round(255 * c)) for c in color] + [255]


def ellipse_points(mean_xy, cov_xy, n_sigma: float = 2.0, n: int = 48) -> np.ndarray | None:
    """(n + 1, 2) points of the n-sigma ellipse of a 2x2 position covariance (None if not PD)."""
    c = np.asarray(cov_xy, dtype=float)
    if not np.all(np.isfinite(c)):
        return None
    w, v = np.linalg.eigh(0.5 * (c + c.T))
    if w.min() <= 0.0:
        return None
    a = np.linspace(0.0, 2.0 * np.pi, n + 1)
    circle = np.stack([np.cos(a), np.sin(a)], axis=1)
    return np.asarray(mean_xy) + n_sigma * (circle * np.sqrt(w)) @ v.T


def write_recording(path: Path, world, robot, signals: dict, recording_id: str, every: int = 1) -> Path:
    """World meshes (static), the true and estimated robot poses with the estimate's 2-sigma
    position ellipse, the reference and the errors over time."""
    rec = rr.RecordingStream("wmr_sense", recording_id=recording_id)
    rec.save(str(path))
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    for e in world.entities:
        if e.roof:
            continue
        mat = world.materials[e.material_id]
        rec.log(f"world/meshes/{e.name}", rr.Mesh3D(vertex_positions=np.asarray(e.mesh.vertices, np.float32),
                                                     triangle_indices=np.asarray(e.mesh.faces, np.uint32),
                                                     albedo_factor=_rgba(mat.color)), static=True)
    ref = np.stack([signals["ref_x"], signals["ref_y"], np.full_like(signals["ref_x"], 0.01)], axis=1)
    rec.log("world/reference", rr.LineStrips3D([ref], colors=[[40, 160, 40, 255]]), static=True)
    fp = robot.footprint
    size = ([fp.length_m, fp.width_m, fp.height_m] if getattr(fp, "shape", "") == "box"
            else [2 * fp.radius_m, 2 * fp.radius_m, fp.height_m])
    rec.log("world/robot/body", rr.Boxes3D(half_sizes=[[s / 2 for s in size]], centers=[[0, 0, size[2] / 2]],
                                           colors=[[30, 100, 200, 255]]), static=True)
    rec.log("world/estimate/body", rr.Boxes3D(half_sizes=[[s / 2 for s in size]], centers=[[0, 0, size[2] / 2]],
                                              colors=[[240, 140, 20, 120]]), static=True)
    t = signals["time_s"]
    for i in range(0, len(t), every):
        rec.set_time("sim_time", duration=float(t[i]))
        for ent, px in (("robot", "true"), ("estimate", "est")):
            rec.log(f"world/{ent}", rr.Transform3D(
                translation=[signals[f"{px}_x"][i], signals[f"{px}_y"][i], 0.0],
                rotation=rr.RotationAxisAngle(axis=[0, 0, 1], radians=float(signals[f"{px}_phi"][i]))))
        ell = ellipse_points([signals["est_x"][i], signals["est_y"][i]],
                             [[signals["est_cov_xx"][i], signals["est_cov_xy"][i]],
                              [signals["est_cov_xy"][i], signals["est_cov_yy"][i]]])
        if ell is not None:
            rec.log("world/estimate_2sigma", rr.LineStrips3D([np.column_stack([ell, np.full(len(ell), 0.03)])],
                                                            colors=[[240, 140, 20, 255]]))
        err = float(np.hypot(signals["true_x"][i] - signals["ref_x"][i], signals["true_y"][i] - signals["ref_y"][i]))
        rec.log("errors/tracking_m", rr.Scalars(err))
        est = float(np.hypot(signals["est_x"][i] - signals["true_x"][i], signals["est_y"][i] - signals["true_y"][i]))
        rec.log("errors/estimation_m", rr.Scalars(est))
    path_pts = np.stack([signals["true_x"], signals["true_y"], np.full_like(t, 0.02)], axis=1)
    rec.log("world/true_path", rr.LineStrips3D([path_pts], colors=[[30, 100, 200, 255]]), static=True)
    rec.flush()
    rec.disconnect()
    return path
