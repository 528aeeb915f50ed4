"""``World.cast``'s packing and unpacking loops, compiled with Numba: one pass each over the
rays, where NumPy needs a dozen small calls (their fixed cost dominated the casts of a tick).

Both reproduce NumPy's float32 / float64 arithmetic operation for operation (no fast-math, no
fused multiply-add), so a cast gives the same bits as the NumPy formulation in
``tests/test_world_kernels.py``.  ``nogil``: large batches are packed by a few threads.
"""
from __future__ import annotations

import numba
import numpy as np

_UNIT_TOL = np.float32(1e-6)


@numba.njit(cache=True, nogil=True, error_model="numpy")   # x / 0 -> inf or nan, as in NumPy
def pack_rays(rays: np.ndarray, o: np.ndarray, d: np.ndarray, a: int, b: int) -> None:
    """rays[a:b] = float32 origins (one row, or rows a:b of ``o``) and directions d[a:b], the
    directions divided by their float32 norm unless every |norm^2 - 1| <= 1e-6 (or any is NaN,
    as NumPy's max of them then is)."""
    one = o.shape[0] == 1
    worst = np.float32(0.0)
    nan = False
    for i in range(a, b):
        j = 0 if one else i
        rays[i, 0] = np.float32(o[j, 0])
        rays[i, 1] = np.float32(o[j, 1])
        rays[i, 2] = np.float32(o[j, 2])
        x, y, z = np.float32(d[i, 0]), np.float32(d[i, 1]), np.float32(d[i, 2])
        rays[i, 3], rays[i, 4], rays[i, 5] = x, y, z
        dev = abs(x * x + y * y + z * z - np.float32(1.0))
        if dev != dev:
            nan = True
        elif dev > worst:
            worst = dev
    if nan or not worst > _UNIT_TOL:
        return
    for i in range(a, b):
        x, y, z = rays[i, 3], rays[i, 4], rays[i, 5]
        norm = np.sqrt(x * x + y * y + z * z)
        rays[i, 3], rays[i, 4], rays[i, 5] = x / norm, y / norm, z / norm


@numba.njit(cache=True)
def unpack_hits(t32: np.ndarray, mesh_id: np.ndarray, max_range: float, lut: np.ndarray,
                t: np.ndarray, miss: np.ndarray, material_id: np.ndarray) -> bool:
    """Distances (float64; inf on a miss), misses (no geometry, or beyond a finite
    ``max_range``: their ``mesh_id`` set to -1 in place) and material ids (``lut[mesh_id]``, its
    last entry for -1).  Returns whether any ray missed."""
    finite = max_range - max_range == 0.0
    any_miss = False
    last = lut.shape[0] - 1
    for i in range(t32.shape[0]):
        ti = np.float64(t32[i])
        m = mesh_id[i] == -1 or (finite and ti > max_range)
        miss[i] = m
        if m:
            any_miss = True
            t[i] = np.inf
            mesh_id[i] = -1
            material_id[i] = lut[last]
        else:
            t[i] = ti
            material_id[i] = lut[mesh_id[i]]
    return any_miss
