"""ROS occupancy-grid maps (map_server's ``map.yaml`` + PGM/PNG image) -> walls of a given height.

A cell is occupied when its occupancy p exceeds ``occupied_thresh``: p = (255 - v) / 255 for an
image value v (``negate: 0``), p = v / 255 with ``negate: 1`` (``mode: trinary`` and ``scale``
read alike; ``mode: raw``: p = v / 100).  Occupied cells are merged into rectangles (runs along
the rows, then equal runs of neighbouring rows), each an axis-aligned box from z = 0 to the wall
height in the map frame, turned by the origin's yaw; all boxes form one mesh file.  Row 0 of the
image is the map's top edge (largest y), as map_server reads it.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..config import load_yaml
from ..errors import ConfigError

MAX_CELLS = 16_000_000


def read_map(path: Path) -> dict:
    """The map's fields and its occupied-cell mask (rows from the top)."""
    from PIL import Image

    file = str(path)
    data = load_yaml(path)
    for key in ("image", "resolution", "origin"):
        if key not in data:
            raise ConfigError(file, key, "missing (a map_server map file has image, resolution and origin)")
    try:
        res = float(data["resolution"])
        origin = [float(v) for v in data["origin"]]
    except (TypeError, ValueError):
        raise ConfigError(file, "resolution", "resolution and origin must be numbers") from None
    if not (math.isfinite(res) and res > 0):
        raise ConfigError(file, "resolution", "must be a positive number of metres per cell")
    if len(origin) != 3 or not all(math.isfinite(v) for v in origin):
        raise ConfigError(file, "origin", "must be [x, y, yaw] (m, m, rad)")
    occ_t = float(data.get("occupied_thresh", 0.65))
    if not 0.0 <= occ_t <= 1.0:
        raise ConfigError(file, "occupied_thresh", "must lie in 0..1")
    mode = str(data.get("mode", "trinary"))
    if mode not in ("trinary", "scale", "raw"):
        raise ConfigError(file, "mode", f"unknown mode {mode!r} (trinary, scale or raw)")
    img_path = Path(str(data["image"]))
    img_path = img_path if img_path.is_absolute() else path.parent / img_path
    try:
        with Image.open(img_path) as im:
            if im.width * im.height > MAX_CELLS:
                raise ConfigError(file, "image", f"the map has more than {MAX_CELLS} cells")
            v = np.asarray(im.convert("L"), dtype=float)
    except ConfigError:
        raise
    except FileNotFoundError:
        raise ConfigError(file, "image", f"image '{img_path}' not found") from None
    except Exception as exc:      # Pillow raises many kinds for a file that is not an image
        raise ConfigError(file, "image", f"cannot read image '{img_path.name}': {exc.__class__.__name__}") from None
    if mode == "raw":
        p = v / 100.0
    else:
        p = v / 255.0 if int(data.get("negate", 0)) else (255.0 - v) / 255.0
    return {"resolution": res, "origin": origin, "occupied": p > occ_t, "image": img_path}


def rectangles(mask: np.ndarray) -> list[tuple[int, int, int, int]]:
    """Occupied cells as (row0, row1, col0, col1) half-open rectangles covering the mask exactly."""
    runs_prev: dict[tuple[int, int], int] = {}      # (col0, col1) -> first row of the open rectangle
    out = []
    h = mask.shape[0]
    for i in range(h + 1):
        runs = set()
        if i < h:
            row = np.concatenate([[False], mask[i], [False]])
            d = np.diff(row.astype(np.int8))
            starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
            runs = set(zip(starts.tolist(), ends.tolist()))
        nxt = {}
        for key, r0 in runs_prev.items():
            if key in runs:
                nxt[key] = r0
            else:
                out.append((r0, i, key[0], key[1]))
        for key in runs:
            nxt.setdefault(key, i)
        runs_prev = nxt
    return out


def walls_mesh(m: dict, height: float):
    """One trimesh of the occupied rectangles extruded to ``height`` (map frame, origin applied)."""
    import trimesh

    res, (ox, oy, yaw) = m["resolution"], m["origin"]
    h = m["occupied"].shape[0]
    boxes = []
    for r0, r1, c0, c1 in rectangles(m["occupied"]):
        x0, x1 = c0 * res, c1 * res
        y0, y1 = (h - r1) * res, (h - r0) * res
        b = trimesh.creation.box(extents=(x1 - x0, y1 - y0, height))
        b.apply_translation(((x0 + x1) / 2, (y0 + y1) / 2, height / 2))
        boxes.append(b)
    if not boxes:
        return None
    mesh = trimesh.util.concatenate(boxes)
    c, s = math.cos(yaw), math.sin(yaw)
    tf = np.array([[c, -s, 0, ox], [s, c, 0, oy], [0, 0, 1, 0], [0, 0, 0, 1]], dtype=float)
    mesh.apply_transform(tf)
    return mesh


def floor_entry(m: dict) -> dict:
    """A floor plane under the whole map (no obstacle)."""
    res, (ox, oy, yaw) = m["resolution"], m["origin"]
    h, w = m["occupied"].shape
    cx, cy = w * res / 2, h * res / 2
    c, s = math.cos(yaw), math.sin(yaw)
    return {"name": "floor", "plane": {"size": [w * res, h * res]},
            "pose": {"xyz": [ox + c * cx - s * cy, oy + s * cx + c * cy, 0.0], "rpy_deg": [0.0, 0.0, math.degrees(yaw)]},
            "material": "floor", "obstacle": False}
