"""The range sensors' per-ray loops, compiled with Numba: one pass over a phase's rays each,
where NumPy needs dozens of small calls (the sonar's echoes, its crosstalk).

Each loop does the floating-point operations of the NumPy code it replaces, in the same order,
so readings stay bit-identical: a row dot product is ``(x0 y0 + x2 y2) + (x1 y1 + 0)`` (how
``np.einsum('ij,ij->i')`` sums it), a row norm ``sqrt((x0^2 + x1^2) + x2^2)`` (``np.linalg.norm``).
Matrix products (BLAS) and transcendental functions stay in NumPy, outside these loops.
Serial and ``cache=True``, as the renderer's kernels (wmr_sense/sensors/cameras/kernels.py), and
with NumPy's error model: a division by zero gives inf or NaN, as in NumPy, not an exception.
"""
from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, error_model="numpy", inline="always")
def _dot(a, i, b, j) -> float:
    """Row i of a . row j of b, as np.einsum sums it (two lanes, the second padded with +0)."""
    return (a[i, 0] * b[j, 0] + a[i, 2] * b[j, 2]) + (a[i, 1] * b[j, 1] + 0.0)


@numba.njit(cache=True, error_model="numpy", inline="always")
def _floor(x: float, lo: float) -> float:
    """np.maximum(x, lo) (NaN stays NaN)."""
    return lo if x <= lo else x


@numba.njit(cache=True, error_model="numpy", inline="always")
def _unit_into(out, a, i) -> None:
    """out[0] = row i of a over its norm."""
    x, y, z = a[i, 0], a[i, 1], a[i, 2]
    ln = np.sqrt((x * x + y * y) + z * z)
    out[0, 0], out[0, 1], out[0, 2] = x / ln, y / ln, z / ln


@numba.njit(cache=True, error_model="numpy", inline="always")
def _incidence(u, normal, i) -> float:
    """clip(-u[0] . normal[i], 0, 1), as np.clip (NaN and -0 pass through)."""
    c = -_dot(u, 0, normal, i)
    if c < 0.0:
        return 0.0
    if c > 1.0:
        return 1.0
    return c


@numba.njit(cache=True, error_model="numpy")
def take_first(best_r, best_entity, best_kind, sonar, range_m, energy, entity, kind: int,
               threshold: float, lo: float, hi: float) -> None:
    """Fold candidate echoes into each transducer's first audible echo (energy >= threshold,
    range in [lo, hi], strictly shorter than the best so far: ties keep the earlier one)."""
    for i in range(range_m.shape[0]):
        r, s = range_m[i], sonar[i]
        if energy[i] >= threshold and r >= lo and r <= hi and r < best_r[s]:
            best_r[s], best_entity[s], best_kind[s] = r, entity[i], kind


@numba.njit(cache=True, error_model="numpy")
def echo_phase(sonar, weight, ids, path, gain, d, unit: bool, dist, point, normal, material, entity,
               specular, cos_crit, rho, max_path: float, offset: float,
               kind: int, threshold: float, lo: float, hi: float, best_r, best_entity, best_kind):
    """One leg of the echo trace: rays ``ids`` (index into the primary rays: ``sonar``, ``weight``)
    that have come ``path`` with mirror gain ``gain`` along ``d`` (unit, or made unit here when
    ``unit`` is False) and met ``dist`` (inf: no hit; a hit past ``max_path`` in total counts as
    none).  Each hit's echo
    E = w^2 gain^2 g / path^2 is folded into the first echoes; the rays mirrored by a specular
    surface past its critical angle come back as the next leg: (ids, path, gain, direction,
    hit point, next origin, entity mirroring) of those rays."""
    m = dist.shape[0]
    o_ids, o_ent = np.empty(m, np.int64), np.empty(m, np.int64)
    o_path, o_gain = np.empty(m), np.empty(m)
    o_d, o_p, o_o = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3))
    di = np.empty((1, 3))
    k = 0
    for i in range(m):
        t = dist[i]
        if not np.isfinite(t):
            continue
        p = path[i] + t
        if not p <= max_path:
            continue
        mat = material[i]
        if unit:
            di[0, 0], di[0, 1], di[0, 2] = d[i, 0], d[i, 1], d[i, 2]
        else:
            _unit_into(di, d, i)
        c = _incidence(di, normal, i)
        cc, r = cos_crit[mat], rho[mat]
        if specular[mat]:
            ret = (1.0 if c >= cc else 0.0) * r
        else:
            ret = r * (c * c)
        j = ids[i]
        w, g = weight[j], gain[i]
        pm = _floor(p, 1e-9)
        e = w * w * (g * g) * ret / (pm * pm)
        s = sonar[j]
        if e >= threshold and p >= lo and p <= hi and p < best_r[s]:
            best_r[s], best_entity[s], best_kind[s] = p, entity[i], kind
        if specular[mat] and c < cc:
            o_ids[k], o_path[k], o_gain[k], o_ent[k] = j, p, g * r, entity[i]
            c2 = 2.0 * c
            for a in range(3):
                n = normal[i, a]
                o_d[k, a] = di[0, a] + c2 * n
                o_p[k, a] = point[i, a]
                o_o[k, a] = point[i, a] + n * offset
            k += 1
    return o_ids[:k], o_path[:k], o_gain[:k], o_d[:k], o_p[:k], o_o[:k], o_ent[:k]


@numba.njit(cache=True, error_model="numpy")
def corner_geometry(origin, axis, ids, d, point, path):
    """For mirrored rays heading on along ``d`` from ``point``: the cosine between ``d`` and the
    way back to their transducer, the cosine of that arrival off the transducer's axis, and
    the one-way range of the closed path 0.5 (path + |origin - point|)."""
    m = ids.shape[0]
    back, off, rng = np.empty(m), np.empty(m), np.empty(m)
    u = np.empty((1, 3))
    nu = np.empty((1, 3))
    for i in range(m):
        j = ids[i]
        for a in range(3):
            u[0, a] = origin[j, a] - point[i, a]
            nu[0, a] = -u[0, a]
        length = np.sqrt((u[0, 0] * u[0, 0] + u[0, 1] * u[0, 1]) + u[0, 2] * u[0, 2])
        lm = _floor(length, 1e-12)
        back[i] = _dot(d, i, u, 0) / lm
        off[i] = _dot(axis, j, nu, 0) / lm
        rng[i] = 0.5 * (path[i] + length)
    return back, off, rng


@numba.njit(cache=True, error_model="numpy")
def crosstalk_geometry(origin, point, hit, rx_origin):
    """Scattering points (the primary rays' first hits, ``hit`` True) seen from their own
    transducer (unit ``a`` towards it, distance ``la``) and from each receiver r of the slot
    (unit ``b[r]`` towards it, distance ``lb[r]``); also the hit rays' indices."""
    n = 0
    for i in range(hit.shape[0]):
        n += hit[i]
    idx = np.empty(n, np.int64)
    a, la = np.empty((n, 3)), np.empty(n)
    nrx = rx_origin.shape[0]
    b, lb = np.empty((nrx, n, 3)), np.empty((nrx, n))
    k = 0
    for i in range(hit.shape[0]):
        if not hit[i]:
            continue
        idx[k] = i
        x, y, z = origin[i, 0] - point[i, 0], origin[i, 1] - point[i, 1], origin[i, 2] - point[i, 2]
        ln = np.sqrt((x * x + y * y) + z * z)
        la[k] = ln
        a[k, 0], a[k, 1], a[k, 2] = x / ln, y / ln, z / ln
        for r in range(nrx):
            x, y, z = rx_origin[r, 0] - point[i, 0], rx_origin[r, 1] - point[i, 1], rx_origin[r, 2] - point[i, 2]
            ln = np.sqrt((x * x + y * y) + z * z)
            lb[r, k] = ln
            b[r, k, 0], b[r, k, 1], b[r, k, 2] = x / ln, y / ln, z / ln
        k += 1
    return idx, a, la, b, lb


@numba.njit(cache=True, error_model="numpy")
def crosstalk_energy(rx, col, idx, a, la, b, lb, normal, material, weight, receive, specular, cos_crit, rho):
    """Energy and one-way range of receiver ``rx[c]`` (row of ``b``, ``lb``) hearing scattering
    point ``col[c]`` (row of ``a``, ``la``; primary ray ``idx[col[c]]``) of another transducer's
    ping, ``receive[c]`` its receive weight: E = w P_rx g / R^2, R = (la + lb) / 2, g = rho (n.a)(n.b)
    on a diffuse surface, rho if the bisector of a and b is within the critical angle on a
    specular one, 0 unless both sides face the surface."""
    m = rx.shape[0]
    energy, rng = np.empty(m), np.empty(m)
    half = np.empty((1, 3))
    bj = np.empty((1, 3))
    for c in range(m):
        r, j = rx[c], col[c]
        i = idx[j]
        for q in range(3):
            bj[0, q] = b[r, j, q]
            half[0, q] = a[j, q] + b[r, j, q]
        ca = _dot(normal, i, a, j)
        cb = _dot(normal, i, bj, 0)
        hn = np.sqrt((half[0, 0] * half[0, 0] + half[0, 1] * half[0, 1]) + half[0, 2] * half[0, 2])
        cos_h = _dot(normal, i, half, 0) / _floor(hn, 1e-12)
        mat = material[i]
        if specular[mat]:
            g = rho[mat] * (1.0 if cos_h >= cos_crit[mat] else 0.0)
        else:
            g = rho[mat] * _floor(ca, 0.0) * _floor(cb, 0.0)
        g = g * (1.0 if (ca > 0.0 and cb > 0.0) else 0.0)
        rr = 0.5 * (la[j] + lb[r, j])
        rng[c] = rr
        energy[c] = weight[i] * receive[c] * g / (rr * rr)
    return energy, rng


@numba.njit(cache=True, error_model="numpy")
def surface_returns(directions, distance, normal, material, table):
    """Per ray (directions of any length): the cosine of incidence clip(-d.n, 0, 1) with d the
    unit direction, the hit material's ``table`` value (0 on a miss: distance inf) and the
    return table cos / D^2 (0 on a miss): what an optical ranger's return power follows."""
    n = distance.shape[0]
    cos_i, value, power = np.empty(n), np.empty(n), np.empty(n)
    unit = np.empty((1, 3))
    for i in range(n):
        _unit_into(unit, directions, i)
        c = _incidence(unit, normal, i)
        cos_i[i] = c
        t = distance[i]
        if np.isfinite(t):
            f = table[material[i] if material[i] > 0 else 0]
            value[i] = f
            power[i] = f * c / (t * t)
        else:
            value[i] = 0.0
            power[i] = 0.0
    return cos_i, value, power


@numba.njit(cache=True, error_model="numpy")
def mixed_pixels(dist, seen, power, threshold: float):
    """A laser beam's range from its footprint rays (rows of ``dist``, the first on the axis):
    where the seen rays' ranges spread by more than ``threshold`` (a depth discontinuity), the
    power-weighted mean sum(w r) / sum(w) (w = ``power`` of the seen rays); else the axis ray's
    range.  Returns (range, detected) per beam."""
    n, k = dist.shape
    r, detected = np.empty(n), np.empty(n, np.bool_)
    for i in range(n):
        lo, hi = np.inf, -np.inf
        any_seen = False
        for j in range(k):
            if seen[i, j]:
                any_seen = True
                lo = min(lo, dist[i, j])
                hi = max(hi, dist[i, j])
        if any_seen and hi - lo > threshold:
            num, den = 0.0, 0.0
            for j in range(k):
                w = power[i, j] if seen[i, j] else 0.0
                num += w * (dist[i, j] if seen[i, j] else 0.0)
                den += w
            r[i] = num / _floor(den, 1e-300)
            detected[i] = True
        else:
            r[i] = dist[i, 0]
            detected[i] = seen[i, 0]
    return r, detected


@numba.njit(cache=True, error_model="numpy")
def scan_rays(cos_yaw, sin_yaw, xy, dirs, lever, k: int):
    """World rays of a scan cast over time: beam i (rows i k .. i k + k - 1 of ``dirs``, the
    body-frame directions of its footprint rays) leaves the body pose (``xy[i]``, yaw with
    ``cos_yaw[i]``, ``sin_yaw[i]``) from the lever arm ``lever``.  Returns origins, directions."""
    m = dirs.shape[0]
    o, d = np.empty((m, 3)), np.empty((m, 3))
    lx, ly, lz = lever[0], lever[1], lever[2]
    for r in range(m):
        i = r // k
        c, s = cos_yaw[i], sin_yaw[i]
        d[r, 0] = c * dirs[r, 0] - s * dirs[r, 1]
        d[r, 1] = s * dirs[r, 0] + c * dirs[r, 1]
        d[r, 2] = dirs[r, 2]
        o[r, 0] = (c * lx - s * ly) + xy[i, 0]
        o[r, 1] = (s * lx + c * ly) + xy[i, 1]
        o[r, 2] = lz + 0.0
    return o, d


@numba.njit(cache=True, error_model="numpy")
def refine_rows(sonar, cell, dist, d, normal, material, origin, specular, rho, delta, w_max, best_r,
                threshold: float, hi: float, rx_sonar, rx_origin, rx_axis, edge: float, nb_ptr, nb):
    """Coarse rays (rows; each transducer's rows contiguous and in cell order, ``cell`` the
    row's cell) whose cells may hold an echo earlier than the transducers' first so far
    (``best_r``), from bounds on how much a cell can differ from its coarse ray: within a cell
    of angular radius delta the hit point moves by at most t delta / cos(psi) on a surface met at
    incidence psi (cos psi floored at 0.1), the range by t tan(psi) delta, the cosine of
    incidence by 2 delta (the ray's turn and the surface's), and the weight is at most the
    cell's largest.  A row is kept when the direct echo could be audible (energy >= threshold)
    and earlier, or heard by another receiver of the slot earlier than that receiver's first
    (the hit point inside its lobe of half angle ``edge``), or when it hits a specular surface
    that could be earlier with the cell's largest weight w times rho over the range squared
    reaching the threshold (every echo through that surface, direct, bounced or around a
    corner, has at most that energy), or when a kept neighbour across a range jump (an edge)
    makes it a candidate: a neighbour that misses, or whose range differs by more than both
    cells' movement."""
    m = dist.shape[0]
    keep = np.zeros(m, np.bool_)
    move = np.full(m, np.inf)
    nrx = rx_sonar.shape[0]
    for j in range(m):
        t = dist[j]
        if not np.isfinite(t):
            continue
        c = -(d[j, 0] * normal[j, 0] + d[j, 1] * normal[j, 1] + d[j, 2] * normal[j, 2])
        c = min(max(c, 0.0), 1.0)
        cf = max(c, 0.1)
        dl = delta[cell[j]]
        mv = t * dl / cf
        move[j] = mv
        lb = t * (1.0 - min(np.sqrt(max(1.0 - cf * cf, 0.0)) / cf * dl, 1.0))
        s = sonar[j]
        if lb < best_r[s] and lb <= hi:
            mat = material[j]
            if specular[mat]:
                lm = max(lb, 1e-9)
                if w_max[cell[j]] * rho[mat] / (lm * lm) >= threshold:
                    keep[j] = True
            else:
                cu = min(1.0, c + 2.0 * dl)
                w = w_max[cell[j]]
                lm = max(lb, 1e-9)
                if w * w * rho[mat] * cu * cu / (lm * lm) >= threshold:
                    keep[j] = True
        if keep[j] or nrx < 2:
            continue
        px = origin[j, 0] + t * d[j, 0]
        py = origin[j, 1] + t * d[j, 1]
        pz = origin[j, 2] + t * d[j, 2]
        for r in range(nrx):
            if rx_sonar[r] == s:
                continue
            vx, vy, vz = px - rx_origin[r, 0], py - rx_origin[r, 1], pz - rx_origin[r, 2]
            lr = max(np.sqrt(vx * vx + vy * vy + vz * vz), 1e-9)
            cr = (vx * rx_axis[r, 0] + vy * rx_axis[r, 1] + vz * rx_axis[r, 2]) / lr
            off = np.arccos(min(max(cr, -1.0), 1.0)) - mv / lr
            if off <= edge and 0.5 * (t + lr) - mv < best_r[rx_sonar[r]]:
                keep[j] = True
                break
    out = keep.copy()
    for j in range(m):
        if not keep[j]:
            continue
        base = j - cell[j]
        for q in range(nb_ptr[cell[j]], nb_ptr[cell[j] + 1]):
            k = base + nb[q]
            if not keep[k] and (not np.isfinite(dist[k]) or abs(dist[k] - dist[j]) > move[j] + move[k]):
                out[k] = True
    return out


@numba.njit(cache=True)
def gather_cells(ptr, members, cells):
    """The fine rays of ``cells`` (CSR ``ptr``/``members``), cell after cell."""
    n = 0
    for c in cells:
        n += ptr[c + 1] - ptr[c]
    out = np.empty(n, np.int64)
    k = 0
    for c in cells:
        for q in range(ptr[c], ptr[c + 1]):
            out[k] = members[q]
            k += 1
    return out


def warm_up() -> None:
    """Load every loop of this module (from Numba's cache, or compile it) with the array types
    the sensors pass, so that a process which forks study workers pays Numba's start-up once."""
    f, i8, i4, b = np.zeros(1), np.zeros(1, np.int64), np.zeros(1, np.int32), np.zeros(1, np.bool_)
    v = np.zeros((1, 3))
    take_first(f, i8, i8.copy(), i8.copy(), f, f, i4, 0, 1.0, 0.0, 1.0)
    echo_phase(i8, f, i8, f, f, v, True, f, v, v, i4, i4, b, f, f, 1.0, 0.0, 0, 1.0, 0.0, 1.0,
               np.full(1, np.inf), i8.copy(), i8.copy())
    corner_geometry(v, v, i8, v, v, f)
    idx, a, la, rx_b, rx_lb = crosstalk_geometry(v, v, b, v)
    crosstalk_energy(i8[:0], i8[:0], idx, a, la, rx_b, rx_lb, v, i4, f, f[:0], b, f, f)
    mixed_pixels(np.zeros((1, 3)), np.zeros((1, 3), np.bool_), np.zeros((1, 3)), 0.05)
    scan_rays(f, f, np.zeros((2, 3))[:, :2], v, np.zeros((4, 4))[:3, 3], 3)   # strided: poses[:, :2], mount_tf[:3, 3]
    surface_returns(v, f, v, i4, f)
    refine_rows(i8, i8, f, v, v, i4, v, b, f, f, f, f, 1.0, 1.0, i8, v, v, 1.0, np.zeros(2, np.int64), i8)
    gather_cells(np.zeros(2, np.int64), i8, i8)
