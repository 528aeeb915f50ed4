"""The sonar echo pipeline as plain NumPy (the shipped code before its loops were compiled):
the reference the compiled kernels of wmr_sense/sensors/kernels.py are tested against."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wmr_sense.sensors.ranging import SURFACE_OFFSET_M, visible
from wmr_sense.sensors.sonar import KIND_CROSSTALK, KIND_DIRECT, KIND_MULTIPATH, sonar_surface_table


@dataclass
class Echoes:
    """Candidate echoes (one row each): which transducer hears it, its one-way true range
    (half the acoustic path), energy, the entity that returned it and how (KIND_*)."""

    sonar: np.ndarray
    range_m: np.ndarray
    energy: np.ndarray
    entity: np.ndarray
    kind: np.ndarray

    @classmethod
    def concat(cls, parts: list["Echoes"]) -> "Echoes":
        if not parts:
            z = np.zeros(0)
            return cls(z.astype(int), z, z, z.astype(int), z.astype(int))
        return cls(*(np.concatenate([getattr(p, f) for p in parts])
                     for f in ("sonar", "range_m", "energy", "entity", "kind")))


def trace_echoes(world, beam: SonarBeam, sonar: np.ndarray, origin: np.ndarray, axis: np.ndarray,
                 direction: np.ndarray, weight: np.ndarray, hits, max_path_m: float,
                 max_bounces: int) -> Echoes:
    """Echoes of primary rays (one row per ray: transducer index, origin, transducer axis,
    direction, transmit weight) given their first ``hits``; specular bounces are cast here."""
    specular, cos_crit, rho = sonar_surface_table(world)
    n = len(hits)
    ids = np.arange(n)
    path = np.zeros(n)
    mirror_gain = np.ones(n)
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d, axis=1, keepdims=True)
    out: list[Echoes] = []
    dist = hits.distance
    for bounce in range(max_bounces + 1):
        h = np.isfinite(dist)
        ids, path, mirror_gain, d = ids[h], path[h] + dist[h], mirror_gain[h], d[h]
        p, nrm, mat, ent = hits.point[h], hits.normal[h], hits.material_id[h], hits.mesh_id[h]
        if len(ids) == 0:
            break
        cos_i = np.clip(-np.einsum("ij,ij->i", d, nrm), 0.0, 1.0)
        spec_hit = specular[mat]
        returns = np.where(spec_hit, (cos_i >= cos_crit[mat]) * rho[mat], rho[mat] * cos_i ** 2)
        w = weight[ids]
        out.append(Echoes(sonar[ids], path, w * w * mirror_gain ** 2 * returns / np.maximum(path, 1e-9) ** 2,
                          ent, np.full(len(ids), KIND_DIRECT if bounce == 0 else KIND_MULTIPATH)))
        go = spec_hit & (cos_i < cos_crit[mat])
        if not np.any(go):
            break
        ids, path, d, p, nrm = ids[go], path[go], d[go], p[go], nrm[go]
        mirror_gain = mirror_gain[go] * rho[mat[go]]
        d = d + 2.0 * cos_i[go][:, None] * nrm
        if bounce >= 1:   # after two mirrorings a path can head straight back (corner reflector)
            u = origin[ids] - p
            length = np.linalg.norm(u, axis=1)
            back = np.einsum("ij,ij->i", d, u) / np.maximum(length, 1e-12) >= math.cos(beam.spacing)
            rx = beam.receive_weight(np.einsum("ij,ij->i", axis[ids], -u) / np.maximum(length, 1e-12))
            rng_m = 0.5 * (path + length)
            ok = back & (rx > 0) & (rng_m <= 0.5 * max_path_m)
            if np.any(ok):
                ok[ok] = visible(world, origin[ids[ok]], p[ok] + nrm[ok] * SURFACE_OFFSET_M)
                out.append(Echoes(sonar[ids[ok]], rng_m[ok],
                                  weight[ids[ok]] * rx[ok] * mirror_gain[ok] / rng_m[ok] ** 2,
                                  ent[go][ok], np.full(int(ok.sum()), KIND_MULTIPATH)))
        if bounce == max_bounces:
            break
        hits = world.cast(p + nrm * SURFACE_OFFSET_M, d, max(max_path_m - float(path.min()), 0.0))
        dist = np.where(path + hits.distance <= max_path_m, hits.distance, np.inf)
    return Echoes.concat(out)


def first_echo(echoes: Echoes, n_sonars: int, threshold: float, lo_m: float, hi_m: float):
    """Per transducer the earliest audible echo: (range_m (inf if none), entity, kind)."""
    ok = (echoes.energy >= threshold) & (echoes.range_m >= lo_m) & (echoes.range_m <= hi_m)
    s, r, e, k = echoes.sonar[ok], echoes.range_m[ok], echoes.entity[ok], echoes.kind[ok]
    order = np.lexsort((r, s))            # by transducer, then by range
    first = np.ones(len(order), dtype=bool)
    first[1:] = s[order][1:] != s[order][:-1]
    pick = order[first]
    rng_m = np.full(n_sonars, np.inf)
    entity = np.full(n_sonars, -1)
    kind = np.full(n_sonars, -1)
    rng_m[s[pick]], entity[s[pick]], kind[s[pick]] = r[pick], e[pick], k[pick]
    return rng_m, entity, kind


def crosstalk_echoes(world, beam: SonarBeam, sonar, origin, axis_of, origin_of, weight, hits, group,
                     threshold: float) -> Echoes:
    """Audible echoes (energy >= threshold, scattering point in sight) of each ray's first hit
    heard by the other transducers of the same slot."""
    specular, cos_crit, rho = sonar_surface_table(world)
    h = hits.hit
    p, nrm, mat, ent, tx, w = hits.point[h], hits.normal[h], hits.material_id[h], hits.mesh_id[h], sonar[h], weight[h]
    av = origin[h] - p
    la = np.linalg.norm(av, axis=1)
    a = av / la[:, None]
    out = []
    cos_edge = math.cos(beam.half_extent)
    for rx in group:
        bv = origin_of[rx] - p
        lb = np.linalg.norm(bv, axis=1)
        b = bv / lb[:, None]
        cos_rx = -(b @ axis_of[rx])
        s = np.flatnonzero((tx != rx) & (cos_rx >= cos_edge))       # from another ping, inside rx's lobe
        if len(s) == 0:
            continue
        ca, cb = np.einsum("ij,ij->i", nrm[s], a[s]), np.einsum("ij,ij->i", nrm[s], b[s])
        half = a[s] + b[s]
        cos_h = np.einsum("ij,ij->i", nrm[s], half) / np.maximum(np.linalg.norm(half, axis=1), 1e-12)
        m = mat[s]
        g = np.where(specular[m], rho[m] * (cos_h >= cos_crit[m]), rho[m] * np.clip(ca, 0, None) * np.clip(cb, 0, None))
        g = g * ((ca > 0) & (cb > 0))
        r = 0.5 * (la[s] + lb[s])
        e = w[s] * beam.receive_weight(cos_rx[s]) * g / r ** 2
        keep = e >= threshold
        if np.any(keep):
            keep[keep] = visible(world, np.broadcast_to(origin_of[rx], (int(keep.sum()), 3)),
                                 p[s][keep] + nrm[s][keep] * SURFACE_OFFSET_M)
        out.append(Echoes(np.full(int(keep.sum()), rx), r[keep], e[keep], ent[s][keep],
                          np.full(int(keep.sum()), KIND_CROSSTALK)))
    return Echoes.concat(out)


def reference_first_echoes(sensor, request, hits, world):
    """(range, entity, kind) per transducer of a sonar or sonar array's request, the old way."""
    core, rays = sensor.core, request.data["rays"]
    group = request.data.get("group", [0])
    sonar = np.asarray(group)[rays["local"]]
    parts = [trace_echoes(world, core.beam, sonar, request.origins, rays["axis"], request.directions,
                          rays["weight"], hits, core.max_path_m(world), sensor.spec.max_bounces)]
    if getattr(sensor.spec, "crosstalk", False) and len(group) > 1:
        axis_of = {g: rays["tfs"][i][:3, 0] for i, g in enumerate(group)}
        origin_of = {g: rays["tfs"][i][:3, 3] for i, g in enumerate(group)}
        parts.append(crosstalk_echoes(world, core.beam, sonar, request.origins, axis_of, origin_of,
                                      rays["weight"], hits, group, core.threshold))
    k = core.speed_ratio(world)
    echoes = Echoes.concat(parts)
    n = getattr(sensor, "n", 1)
    return first_echo(echoes, n, core.threshold, core.spec.min_range_m / k, core.spec.max_range_m / k), echoes
