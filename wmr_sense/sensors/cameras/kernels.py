"""The renderer's per-ray loops, compiled with Numba (one pass over a tile's rays each, where
NumPy needs several: these loops are what keeps a render close to the cost of its ray cast).

Serial on purpose: the ray cast between them already uses every core, and the loops are bound
by memory, not arithmetic.  ``cache=True`` keeps the compiled code next to this file.
"""
from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def transform_rays(origins: np.ndarray, dirs: np.ndarray, R: np.ndarray, t: np.ndarray, out: np.ndarray) -> None:
    """Sensor-frame rays to world rays into ``out`` (n, 6) float32: origin R o + t (t alone when
    ``origins`` has no rows, a central camera), direction R d.  origins (0 or n, 3), dirs (n, 3).
    R and t are held in locals: the compiler cannot tell that ``out`` does not overlap them."""
    r00, r01, r02 = R[0, 0], R[0, 1], R[0, 2]
    r10, r11, r12 = R[1, 0], R[1, 1], R[1, 2]
    r20, r21, r22 = R[2, 0], R[2, 1], R[2, 2]
    tx, ty, tz = t[0], t[1], t[2]
    central = origins.shape[0] == 0
    for i in range(dirs.shape[0]):
        x, y, z = dirs[i, 0], dirs[i, 1], dirs[i, 2]
        out[i, 3] = r00 * x + r01 * y + r02 * z
        out[i, 4] = r10 * x + r11 * y + r12 * z
        out[i, 5] = r20 * x + r21 * y + r22 * z
        if central:
            out[i, 0], out[i, 1], out[i, 2] = tx, ty, tz
        else:
            x, y, z = origins[i, 0], origins[i, 1], origins[i, 2]
            out[i, 0] = r00 * x + r01 * y + r02 * z + tx
            out[i, 1] = r10 * x + r11 * y + r12 * z + ty
            out[i, 2] = r20 * x + r21 * y + r22 * z + tz


@numba.njit(cache=True)
def hit_faces(geometry_ids: np.ndarray, primitive_ids: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """Global face index of each ray's hit (entity offset + primitive); misses (geometry id -1)
    get the dummy face ``offsets[-1] - 1``."""
    out = np.empty(geometry_ids.shape[0], dtype=np.int64)
    dummy = offsets[-1] - 1
    for i in range(geometry_ids.shape[0]):
        g = geometry_ids[i]
        out[i] = dummy if g < 0 else offsets[g] + primitive_ids[i]
    return out


@numba.njit(cache=True)
def scatter_rays(base: int, at: np.ndarray, palette: np.ndarray, pick: np.ndarray, t_hit: np.ndarray,
                 geometry_ids: np.ndarray, miss_depth: float, image: np.ndarray, depth: np.ndarray,
                 mesh: np.ndarray) -> int:
    """Write ray i into flat slot ``base + at[i]``: colour ``palette[pick[i]]`` (uint8 RGB),
    depth ``t_hit[i]`` (``miss_depth`` for a miss) and entity id (-1 for a miss).  Returns the
    number of misses."""
    misses = 0
    for i in range(at.shape[0]):
        j = base + at[i]
        c = pick[i]
        image[j, 0] = palette[c, 0]
        image[j, 1] = palette[c, 1]
        image[j, 2] = palette[c, 2]
        g = geometry_ids[i]
        if g < 0:
            depth[j] = miss_depth
            mesh[j] = -1
            misses += 1
        else:
            depth[j] = t_hit[i]
            mesh[j] = g
    return misses


@numba.njit(cache=True)
def resolve_subsamples(colors: np.ndarray, depth_sub: np.ndarray, mesh_sub: np.ndarray, n_sub: int,
                       image: np.ndarray, depth: np.ndarray, mesh: np.ndarray) -> None:
    """Pixels from their s x s sub-rays, stored as n_sub planes of m pixels (sub-ray k of pixel p
    at k m + p): the rounded mean colour (a float quotient of integers, truncated: exact, and
    faster than integer division), and the nearest sub-ray's depth (NaN if none hits) and
    entity id."""
    m = image.shape[0]
    half = n_sub // 2
    for p in range(m):
        r = half
        g = half
        b = half
        best = 0
        nearest = depth_sub[p]
        for k in range(n_sub):
            q = k * m + p
            r += colors[q, 0]
            g += colors[q, 1]
            b += colors[q, 2]
            if depth_sub[q] < nearest:
                nearest = depth_sub[q]
                best = k
        image[p, 0] = np.uint8(r / n_sub)
        image[p, 1] = np.uint8(g / n_sub)
        image[p, 2] = np.uint8(b / n_sub)
        depth[p] = nearest if nearest < np.inf else np.nan
        mesh[p] = mesh_sub[best * m + p]
