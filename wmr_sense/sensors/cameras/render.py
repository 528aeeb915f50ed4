"""Per-pixel rendering of any camera in a mesh world (vision.md §6.3): lift every (sub)pixel to
its ray, cast all rays through ``World.cast``, shade the hits.

- Shading: the material colour (or the mesh's texture, trimesh ``TextureVisuals`` uv + image),
  Lambertian under one light (directional, or a point light when ``light_position_m`` is set)
  plus an ambient term; rays that escape see a sky gradient (or the ground colour below the
  horizon).
- Shadows (``shadows: true``): each lit hit casts one ray toward the light; if it is blocked
  (before the point light), only the ambient term remains.
- Masks: pixels the camera cannot see through (beyond the mirror rim, on the camera's own
  reflection) are ``mask_color``; supersampled pixels on a mask edge blend.
- Antialiasing: ``supersample`` s casts s x s rays per pixel on a regular sub-grid and
  averages their colours.
- Memory: the image is rendered in tiles of about ``tile_rays`` rays; the sensor-frame rays
  of each tile are cached across frames when the whole image needs at most ``cache_rays``.
- Depth: per pixel the nearest hit distance (m) along the viewing rays from the viewpoint (from
  the mirror point for non-central mirrors); NaN where nothing is hit.
- World: anything with the :class:`wmr_sense.protocols.RayCaster` casts (a ``World``, or a view
  of it with moving bodies posed at the tick) and its ``entities`` (meshes in world coordinates
  with their material ids; a hit's entity id indexes them) and ``materials`` (colours).  The face
  tables are built once per world object; a new view of the same world (moving bodies posed at
  the tick) recomputes only the entities it does not share with the last one.
- Speed: the rays go through the caster's raw float32 cast (``cast_rays32``: distance, entity id,
  triangle id), skipping ``cast``'s float64 post-processing, which costs as much as the cast
  itself.  Faces are flat, so with a
  directional light and a central camera the shaded colour of every triangle is computed once
  per frame and each ray only looks its triangle up; textures, point lights, shadows and
  non-central mirrors shade per ray.  The per-ray passes (ray transform, face lookup, writing
  the images) are compiled loops (``kernels.py``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
from trimesh.visual.material import PBRMaterial, SimpleMaterial
from trimesh.visual.texture import TextureVisuals

from ...config import NonNegFloat, Probability, StrictModel, Vec3
from ...errors import NumericalError
from ...world.mesh import TriMesh
from . import kernels

Color = tuple[Probability, Probability, Probability]


class Shading(StrictModel):
    """How surfaces are lit; colours are linear RGB in [0, 1]."""

    light_direction: Vec3 = (0.5, 0.3, 0.8)              # toward the light, world frame
    light_position_m: Optional[Vec3] = None               # a point light instead (world frame)
    light_intensity: NonNegFloat = 0.6
    ambient: NonNegFloat = 0.42
    zenith_color: Color = (0.45, 0.62, 0.92)
    horizon_color: Color = (0.86, 0.9, 0.96)
    ground_color: Color = (0.3, 0.3, 0.3)                 # escaping rays below the horizon
    mask_color: Color = (0.0, 0.0, 0.0)
    textures: bool = True
    shadows: bool = False       # cast a shadow ray per lit hit (doubles the cost; indoors use a point light)


@dataclass
class RenderResult:
    image: np.ndarray      # (H, W, 3) uint8 RGB
    depth_m: np.ndarray    # (H, W) float32, NaN where nothing is hit
    valid: np.ndarray      # (H, W) bool: at least half the pixel sees through the optics
    mesh_id: np.ndarray    # (H, W) int32 entity index of the nearest hit, -1 for none


@dataclass
class _Texture:
    faces: np.ndarray      # (F, 3) vertex indices
    vertices: np.ndarray   # (V, 3) world coordinates
    uv: np.ndarray         # (V, 2)
    image: np.ndarray      # (h, w, 3) float32 in [0, 1]


def _texture(e) -> Optional[_Texture]:
    """The texture image and uv coordinates of an entity's mesh (trimesh ``TextureVisuals`` with
    a simple material's ``image`` or a PBR material's ``baseColorTexture``), or None."""
    if isinstance(e.mesh, TriMesh):        # bare triangles (PLY, primitives): no texture
        return None
    vis = e.mesh.visual
    if not isinstance(vis, TextureVisuals) or vis.uv is None:
        return None
    mat = vis.material
    img = mat.image if isinstance(mat, SimpleMaterial) else mat.baseColorTexture if isinstance(mat, PBRMaterial) else None
    if img is None:
        return None
    arr = np.asarray(img.convert("RGB"), dtype=np.float32) / 255.0
    return _Texture(np.asarray(e.mesh.faces), np.asarray(e.mesh.vertices, dtype=float), np.asarray(vis.uv, dtype=float), arr)


def _sample_texture(tex: _Texture, prim: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Colour at hit points: barycentric uv on the hit triangle, nearest texel, repeat wrap."""
    f = tex.faces[prim]
    a, b, c = tex.vertices[f[:, 0]], tex.vertices[f[:, 1]], tex.vertices[f[:, 2]]
    v0, v1, v2 = b - a, c - a, pts - a
    d00 = np.einsum("ij,ij->i", v0, v0)
    d01 = np.einsum("ij,ij->i", v0, v1)
    d11 = np.einsum("ij,ij->i", v1, v1)
    d20 = np.einsum("ij,ij->i", v2, v0)
    d21 = np.einsum("ij,ij->i", v2, v1)
    den = d00 * d11 - d01 * d01
    wb = (d11 * d20 - d01 * d21) / den
    wc = (d00 * d21 - d01 * d20) / den
    wa = 1.0 - wb - wc
    uv = wa[:, None] * tex.uv[f[:, 0]] + wb[:, None] * tex.uv[f[:, 1]] + wc[:, None] * tex.uv[f[:, 2]]
    h, w = tex.image.shape[:2]
    x = np.floor(np.mod(uv[:, 0], 1.0) * w).astype(np.int64).clip(0, w - 1)
    y = np.floor((1.0 - np.mod(uv[:, 1], 1.0)) * h).astype(np.int64).clip(0, h - 1)
    return tex.image[y, x]


@dataclass
class _WorldTables:
    offsets: np.ndarray      # (n_entities + 1,) first global face index of each entity; last: the dummy face
    normals: np.ndarray      # (T, 3) unit face normals
    anchor: np.ndarray       # (T, 3) one vertex per face
    base: np.ndarray         # (T, 3) material colour per face
    textures: dict


@dataclass
class _EntityFaces:
    entity: object                # the entity these were computed from (the cache key's owner)
    normals: np.ndarray           # (F, 3) unit face normals
    anchor: np.ndarray            # (F, 3) one vertex per face
    texture: Optional[_Texture]


def _entity_faces(e, textures: bool) -> _EntityFaces:
    tri = np.asarray(e.mesh.vertices, dtype=float)[np.asarray(e.mesh.faces)]
    nrm = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    nrm /= np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-300)
    return _EntityFaces(e, nrm, tri[:, 0], _texture(e) if textures else None)


def _world_tables(world, textures: bool, cache: dict) -> _WorldTables:
    """The face tables of ``world.entities``; ``cache`` (id -> _EntityFaces) keeps each entity's
    faces between worlds that share entities (views of one world with moving bodies), and is
    left holding the entities of this world only."""
    faces = []
    for e in world.entities:
        f = cache.get(id(e))
        faces.append(f if f is not None and f.entity is e else _entity_faces(e, textures))
    cache.clear()
    cache.update((id(f.entity), f) for f in faces)
    offsets = np.cumsum([0] + [len(f.normals) for f in faces])
    offsets[-1] += 1               # a miss gets the dummy face offsets[-1] - 1 = the face count
    base = [np.broadcast_to(np.asarray(world.materials[e.material_id].color, dtype=float), f.normals.shape)
            for e, f in zip(world.entities, faces)]
    return _WorldTables(offsets.astype(np.int64), np.concatenate([f.normals for f in faces]),
                        np.concatenate([f.anchor for f in faces]), np.concatenate(base),
                        {i: f.texture for i, f in enumerate(faces) if f.texture is not None})


def _to_u8(col: np.ndarray) -> np.ndarray:
    return np.rint(np.clip(np.asarray(col, dtype=np.float32) * 255.0, 0.0, 255.0)).astype(np.uint8)


class Renderer:
    """Renders one camera (anything with width, height, ``central`` and ``rays(u, v)`` in its
    sensor frame) into a world."""

    def __init__(self, camera, shading: Shading | None = None, supersample: int = 1,
                 tile_rays: int = 1 << 18, cache_rays: int = 1 << 22):
        if supersample < 1:
            raise ValueError("supersample must be >= 1")
        self.camera = camera
        self.shading = shading or Shading()
        self.ss = int(supersample)
        n_sub = self.ss * self.ss
        self.rows_per_tile = max(1, int(tile_rays) // (camera.width * n_sub))
        self._cache: Optional[dict] = {} if camera.width * camera.height * n_sub <= cache_rays else None
        self._buffers: dict = {}
        self._valid: Optional[np.ndarray] = None
        self._blank: Optional[tuple] = None
        self._blank_sub: dict = {}
        self._sides: Optional[tuple] = None
        self._world_key = None
        self._tables: Optional[_WorldTables] = None
        self._faces: dict = {}
        off = (np.arange(self.ss) + 0.5) / self.ss - 0.5
        self._sub_u, self._sub_v = (a.ravel() for a in np.meshgrid(off, off))

    # ------------------------------------------------------------------ rays
    def _tile_rays(self, r0: int, r1: int):
        """Sensor-frame rays of rows r0..r1 (sub-pixel grid): (origins (n, 3) float32, no rows
        for a central camera, directions (n, 3) float32, flat indices of the valid sub-rays,
        number of sub-rays, the largest distance of an origin from the sensor origin)."""
        if self._cache is not None and r0 in self._cache:
            return self._cache[r0]
        rows = np.arange(r0, r1, dtype=float)
        cols = np.arange(self.camera.width, dtype=float)
        shape = (self._sub_u.size, rows.size, cols.size)       # sub-sample planes, then rows and columns
        u = np.broadcast_to(cols[None, None, :] + self._sub_u[:, None, None], shape)
        v = np.broadcast_to(rows[None, :, None] + self._sub_v[:, None, None], shape)
        o, d, valid = self.camera.rays(u.ravel(), v.ravel())
        idx = np.flatnonzero(valid)
        o = np.zeros((0, 3)) if o is None else o[idx]
        reach = float(np.linalg.norm(o, axis=1).max()) if len(o) else 0.0
        entry = (np.ascontiguousarray(o, dtype=np.float32), np.ascontiguousarray(d[idx], dtype=np.float32),
                 idx, valid.size, reach)
        if self._cache is not None:
            self._cache[r0] = entry
        return entry

    def _prepare_world(self, world) -> _WorldTables:
        if self._world_key is not world:
            self._tables = _world_tables(world, self.shading.textures, self._faces)
            self._world_key = world
        return self._tables

    # ------------------------------------------------------------------ render
    def render(self, world, sensor_tf: np.ndarray) -> RenderResult:
        """Render the camera at ``sensor_tf`` (4x4, the sensor frame in the world)."""
        W, H, n_sub = self.camera.width, self.camera.height, self.ss * self.ss
        tab = self._prepare_world(world)
        t = np.asarray(sensor_tf[:3, 3], dtype=float)
        directional = self.shading.light_position_m is None
        table, table8, plane_dist = self._face_colors(tab, t) if directional else (None, None, None)
        mask8 = _to_u8(self.shading.mask_color)
        if self._blank is not None:    # what no ray reaches: copied, which is faster than filling
            image, depth, valid_px, mesh_px = (b.copy() for b in self._blank)
        else:
            image, depth, valid_px, mesh_px = (np.broadcast_to(mask8, (H, W, 3)).copy(),
                                               np.full((H, W), np.nan, dtype=np.float32),
                                               np.zeros((H, W), dtype=bool), np.full((H, W), -1, dtype=np.int32))
            if self._cache is not None:          # a cached (bounded) image: keep the blank for next frames
                self._blank = tuple(b.copy() for b in (image, depth, valid_px, mesh_px))
        targets = (image.reshape(-1, 3), depth.reshape(-1), mesh_px.reshape(-1))
        known_valid = self._valid is not None       # validity depends on the camera only
        for r0 in range(0, H, self.rows_per_tile):
            r1 = min(H, r0 + self.rows_per_tile)
            tile = self._tile_rays(r0, r1)
            _, _, idx, n, reach = tile
            rays = self._world_rays(r0, tile, sensor_tf)
            dist, mid, prim = world.cast_rays32(rays)      # inf, -1, -1 for a miss
            face = kernels.hit_faces(mid, prim, tab.offsets)
            # faces whose plane passes among the ray origins are seen from both sides: per ray
            redo = None
            if table is not None and reach > 0.0:
                redo = np.take(plane_dist <= reach, face)
                redo = redo if redo.any() else None
            by_face = table8 is not None and not tab.textures and redo is None and not self.shading.shadows
            if by_face:
                palette, pick = table8, face    # the common case: each ray looks its face's colour up
            else:
                col = self._shade(tab, table, rays, mid >= 0, face, mid, dist, redo)
                if not np.isfinite(col).all():
                    raise NumericalError(f"render produced non-finite colours in rows {r0}-{r1}")
                palette, pick = _to_u8(col), np.arange(len(col))     # sky included
                if self.shading.shadows:
                    sel, factor = self._shadowed(world, tab, rays, face, dist)
                    palette[sel] = np.rint(palette[sel] * factor[:, None]).astype(np.uint8)
            if n_sub == 1:
                if kernels.scatter_rays(r0 * W, idx, palette, pick, dist, mid, np.nan, *targets) and by_face:
                    self._paint_sky(targets[0], r0 * W + idx, mid, rays)
                if not known_valid:
                    np.put(valid_px, r0 * W + idx, True)
                continue
            if n not in self._blank_sub:
                self._blank_sub[n] = (np.broadcast_to(mask8, (n, 3)).copy(), np.full(n, np.inf, dtype=np.float32),
                                      np.full(n, -1, dtype=np.int32))
            full, d_sub, m_sub = (b.copy() for b in self._blank_sub[n])
            if kernels.scatter_rays(0, idx, palette, pick, dist, mid, np.inf, full, d_sub, m_sub) and by_face:
                self._paint_sky(full, idx, mid, rays)
            rows = slice(r0 * W, r1 * W)
            kernels.resolve_subsamples(full, d_sub, m_sub, n_sub, targets[0][rows], targets[1][rows], targets[2][rows])
            if not known_valid:
                ok = np.zeros(n, dtype=bool)
                ok[idx] = True
                valid_px[r0:r1] = ok.reshape(n_sub, r1 - r0, W).sum(axis=0) * 2 >= n_sub
        if known_valid:
            valid_px[:] = self._valid
        elif self._cache is not None:
            self._valid = valid_px.copy()
        return RenderResult(image, depth, valid_px, mesh_px)

    def world_rays(self, sensor_tf: np.ndarray) -> list[np.ndarray]:
        """Copies of the (n, 6) float32 world rays (origin, direction) that :meth:`render`
        casts, per tile (for benchmarks and for casting them elsewhere)."""
        H, step = self.camera.height, self.rows_per_tile
        return [self._world_rays(r0, self._tile_rays(r0, min(H, r0 + step)), sensor_tf).copy()
                for r0 in range(0, H, step)]

    def _world_rays(self, r0: int, tile, sensor_tf: np.ndarray) -> np.ndarray:
        """(n, 6) float32 world rays of the tile starting at row r0, in a buffer kept per tile
        while the rays are cached."""
        o, d = tile[0], tile[1]
        rays = self._buffers.get(r0)
        if rays is None:
            rays = np.empty((len(d), 6), dtype=np.float32)
            if self._cache is not None:
                self._buffers[r0] = rays
        kernels.transform_rays(o, d, np.asarray(sensor_tf[:3, :3], dtype=np.float32),
                               np.asarray(sensor_tf[:3, 3], dtype=np.float32), rays)
        return rays

    def _shadowed(self, world, tab, rays, face, dist) -> tuple[np.ndarray, np.ndarray]:
        """Rays whose hit point the light does not reach, and the factor ambient / (ambient +
        I n.L) that leaves them only the ambient light."""
        sh = self.shading
        hits = np.flatnonzero(np.isfinite(dist))
        f = face[hits]
        d = rays[hits, 3:]
        n = tab.normals[f] * -np.sign(np.einsum("ij,ij->i", tab.normals[f], d))[:, None]
        p = rays[hits, :3] + d * dist[hits, None]
        if sh.light_position_m is not None:
            L = np.asarray(sh.light_position_m) - p
            reach = np.linalg.norm(L, axis=1)
            L /= reach[:, None]
        else:
            L = np.broadcast_to(np.asarray(sh.light_direction) / np.linalg.norm(sh.light_direction), p.shape)
            reach = np.full(len(p), np.inf)
        ndl = np.einsum("ij,ij->i", n, L)
        lit = np.flatnonzero(ndl > 0.0)
        if not lit.size:
            return hits[:0], np.zeros(0)
        srays = np.empty((lit.size, 6), dtype=np.float32)
        srays[:, :3] = p[lit] + 1e-4 * (n[lit] + L[lit])
        srays[:, 3:] = L[lit]
        t = world.cast_rays32(srays)[0]
        blocked = t < reach[lit] - 2e-4
        k = lit[blocked]
        return hits[k], sh.ambient / (sh.ambient + sh.light_intensity * ndl[k])

    def _paint_sky(self, image: np.ndarray, at: np.ndarray, geometry_ids: np.ndarray, rays: np.ndarray) -> None:
        """Sky colours for the escaping rays, into rows ``at`` of a flat (n, 3) image (the face
        table has only a dummy row for them)."""
        miss = np.flatnonzero(geometry_ids < 0)
        image[at[miss]] = _to_u8(self._sky(rays[miss, 3:]))

    def _sky(self, dirs: np.ndarray) -> np.ndarray:
        """Colour of escaping rays: horizon-to-zenith gradient above, ground below."""
        sh = self.shading
        dz = dirs[:, 2] / np.linalg.norm(dirs, axis=1)
        s = np.clip(dz, 0.0, 1.0)[:, None]
        sky = (1.0 - s) * np.asarray(sh.horizon_color, np.float32) + s * np.asarray(sh.zenith_color, np.float32)
        return np.where(dz[:, None] >= 0.0, sky, np.asarray(sh.ground_color, np.float32)).astype(np.float32)

    # ------------------------------------------------------------------ shading
    def _light(self, normals: np.ndarray, points: Optional[np.ndarray]) -> np.ndarray:
        """Lambert factor ambient + I max(0, n.L) for normals facing the viewer."""
        sh = self.shading
        if sh.light_position_m is not None:
            L = np.asarray(sh.light_position_m) - points
            L /= np.linalg.norm(L, axis=1, keepdims=True)
            lam = np.einsum("ij,ij->i", normals, L)
        else:
            L = np.asarray(sh.light_direction, dtype=float)
            lam = normals @ (L / np.linalg.norm(L))
        return sh.ambient + sh.light_intensity * np.clip(lam, 0.0, None)

    def _face_colors(self, tab: _WorldTables, viewpoint: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per-face shaded colour seen from ``viewpoint`` (the side turned toward it), float and
        uint8, with a trailing dummy row for misses, and each face plane's distance from the
        viewpoint.  Both sides' colours are computed once per world (the light is directional)."""
        if self._sides is None or self._sides[0] is not tab:
            lam_front, lam_back = self._light(tab.normals, None), self._light(-tab.normals, None)
            front, back = tab.base * lam_front[:, None], tab.base * lam_back[:, None]
            self._sides = (tab, front, back, _to_u8(front), _to_u8(back), np.einsum("ij,ij->i", tab.normals, tab.anchor))
        _, front, back, front8, back8, n_dot_anchor = self._sides
        signed = tab.normals @ viewpoint - n_dot_anchor
        facing = (signed >= 0.0)[:, None]
        table = np.zeros((len(signed) + 1, 3), dtype=np.float32)
        table[:-1] = np.where(facing, front, back)
        table8 = np.zeros((len(signed) + 1, 3), dtype=np.uint8)
        table8[:-1] = np.where(facing, front8, back8)
        return table, table8, np.append(np.abs(signed), np.inf)

    def _shade(self, tab, table, rays, hit, face, gid, dist, redo=None) -> np.ndarray:
        """Colours of one tile's rays: the per-face table where it applies, per-ray Lambert
        for textured entities, point lights (``table`` None) and the ``redo`` rays."""
        dirs = rays[:, 3:]
        col = np.empty((len(rays), 3), dtype=np.float32)
        per_ray = table is None
        textured = [e for e in tab.textures if np.any(gid == e)] if tab.textures else []
        if not per_ray:
            col[:] = np.take(table, face, axis=0)
        miss = ~hit
        if miss.any():
            col[miss] = self._sky(dirs[miss])
        if per_ray or textured or redo is not None:
            if per_ray:
                pick = hit
            else:
                pick = np.isin(gid, textured) if textured else np.zeros(len(gid), dtype=bool)
                if redo is not None:
                    pick |= redo
            sel = np.flatnonzero(pick)
            f = face[sel]
            n = tab.normals[f] * -np.sign(np.einsum("ij,ij->i", tab.normals[f], dirs[sel]))[:, None]
            pts = rays[sel, :3] + dirs[sel] * dist[sel, None]
            base = tab.base[f].copy()
            for e in textured:
                k = np.flatnonzero(gid[sel] == e)
                base[k] = _sample_texture(tab.textures[e], f[k] - tab.offsets[e], pts[k])
            col[sel] = base * self._light(n, pts)[:, None]
        return col
