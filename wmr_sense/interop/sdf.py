"""SDF 1.4-1.9 worlds and models -> a world file's data (meshes as primitives or copied mesh
files, materials from the visuals' colours).

What is read: ``<world>`` and top-level ``<model>``; nested ``<model>``; ``<include>`` of
``model://NAME`` (searched in ``GAZEBO_MODEL_PATH``, ``GZ_SIM_RESOURCE_PATH``, ``IGN_GAZEBO_RESOURCE_PATH``
and the source's folder and its parent) or of a path, with its ``<name>``, ``<pose>`` and
``<static>``; ``<link>``, ``<frame>``; ``<visual>`` or ``<collision>`` geometry box, cylinder,
sphere, plane and mesh (``<uri>``, ``<scale>``); poses with ``relative_to`` (1.7+), ``degrees``
and ``rotation_format`` (1.9); ``<spherical_coordinates>`` (geodetic origin) and
``<magnetic_field>``.  Every other element is counted and reported in one line per kind.
Models that are not static are imported at their initial pose.
"""
from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..geometry import se3
from .common import rpy_deg, xml_root

SUPPORTED_VERSIONS = ("1.4", "1.5", "1.6", "1.7", "1.8", "1.9")
MODEL_PATH_VARS = ("GAZEBO_MODEL_PATH", "GZ_SIM_RESOURCE_PATH", "IGN_GAZEBO_RESOURCE_PATH")
IGNORED_WORLD = {"physics", "scene", "gui", "gravity", "atmosphere", "wind", "audio", "state", "population",
                 "road", "actor", "light", "plugin"}
WHY = {"light": "lights do not change what the sensors measure", "plugin": "plugins are Gazebo code",
       "actor": "animated actors are not imported", "physics": "physics settings do not apply",
       "population": "populations are not expanded", "road": "roads are not imported",
       "joint": "joints are not simulated: links stay at their initial poses",
       "sensor": "Gazebo sensors are not imported (mount wmr-sense sensors in a scenario)",
       "capsule": "no capsule primitive", "ellipsoid": "no ellipsoid primitive", "heightmap": "heightmaps are not imported",
       "polyline": "polylines are not imported", "image": "image geometry is not imported",
       "fuel": "Fuel URIs need a network"}
NOTES = {"not_static": "model(s) not static: imported at their initial pose",
         "submesh": "mesh(es) with <submesh>: the whole mesh is imported"}


@dataclass
class Imported:
    """The world file's pieces and what was left out."""

    meshes: list[dict] = field(default_factory=list)
    materials: dict[str, dict] = field(default_factory=dict)
    copies: dict[Path, str] = field(default_factory=dict)          # source mesh file -> name under meshes/
    skipped: Counter = field(default_factory=Counter)
    geodetic_origin: dict | None = None
    magnetic_field: dict | None = None
    names: set = field(default_factory=set)

    def unique(self, name: str) -> str:
        base, k = name, 1
        while name in self.names:
            k += 1
            name = f"{base}_{k}"
        self.names.add(name)
        return name

    def summary_lines(self) -> list[str]:
        lines = []
        for tag, n in sorted(self.skipped.items()):
            if tag in NOTES:
                lines.append(f"note: {n} {NOTES[tag]}")
            else:
                what = f"<{tag}>" if tag.isidentifier() else tag
                lines.append(f"not imported: {what} x{n}" + (f" ({WHY[tag]})" if tag in WHY else ""))
        return lines


class _Ctx:
    def __init__(self, src: Path, file: str, geometry: str):
        self.src, self.file, self.geometry = src, file, geometry
        self.out = Imported()
        self.depth = 0


# ---------------------------------------------------------------------------- poses
def parse_pose(el, file: str, where: str) -> np.ndarray:
    """A ``<pose>`` element -> 4x4 (identity when None)."""
    if el is None or not (el.text or "").strip():
        return np.eye(4)
    try:
        v = [float(x) for x in el.text.split()]
    except ValueError:
        raise ConfigError(file, where, f"<pose> must hold numbers, got {el.text.strip()[:60]!r}") from None
    fmt = el.get("rotation_format", "euler_rpy")
    if fmt == "quat_xyzw":
        if len(v) != 7:
            raise ConfigError(file, where, "<pose rotation_format='quat_xyzw'> needs 7 numbers")
        x, y, z, w = v[3:]
        n = math.sqrt(x * x + y * y + z * z + w * w)
        if n == 0:
            raise ConfigError(file, where, "<pose> quaternion is zero")
        x, y, z, w = x / n, y / n, z / n, w / n
        tf = np.eye(4)
        tf[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
        tf[:3, 3] = v[:3]
        return tf
    if len(v) != 6 or not all(math.isfinite(a) for a in v):
        raise ConfigError(file, where, f"<pose> needs 6 finite numbers (x y z roll pitch yaw), got {len(v)}")
    rpy = v[3:]
    if el.get("degrees", "false").strip().lower() in ("true", "1"):
        rpy = [math.radians(a) for a in rpy]
    return se3(v[:3], tuple(rpy))


class _Scope:
    """Named frames of one model: each name -> (pose element, default parent name)."""

    def __init__(self, ctx: _Ctx, model_el, model_tf: np.ndarray, where: str):
        self.ctx, self.tf, self.where = ctx, model_tf, where
        self.frames: dict[str, tuple] = {}
        for kind in ("link", "frame", "model"):
            for el in model_el.findall(kind):
                name = el.get("name", "")
                parent = el.get("attached_to", "") if kind == "frame" else ""
                self.frames[name] = (el.find("pose"), parent)
        self._cache: dict[str, np.ndarray] = {}

    def resolve(self, pose_el, default: str, where: str, seen=()) -> np.ndarray:
        """The world pose of ``pose_el`` taken relative to its ``relative_to`` frame (or ``default``:
        '' is the model frame)."""
        rel = pose_el.get("relative_to", "").strip() if pose_el is not None else ""
        base = self.frame(rel if rel else default, where, seen)
        return base @ parse_pose(pose_el, self.ctx.file, where)

    def frame(self, name: str, where: str, seen=()) -> np.ndarray:
        if name in ("", "__model__"):
            return self.tf
        if name == "world":
            return self.ctx.world_tf
        if name in self._cache:
            return self._cache[name]
        if name not in self.frames:
            raise ConfigError(self.ctx.file, where, f"relative_to/attached_to names an unknown frame {name!r}")
        if name in seen:
            raise ConfigError(self.ctx.file, where, f"the frames {' -> '.join(seen + (name,))} form a cycle")
        pose_el, parent = self.frames[name]
        tf = self.resolve(pose_el, parent, where, seen + (name,))
        self._cache[name] = tf
        return tf


# ---------------------------------------------------------------------------- files
def _find_sdf_in_model_folder(folder: Path) -> Path | None:
    cfg = folder / "model.config"
    if cfg.is_file():
        try:
            root = ET.parse(cfg).getroot()
            sdfs = root.findall("sdf")
            best = max(sdfs, key=lambda e: tuple(int(p) for p in (e.get("version", "0").split(".") + ["0"])[:2]
                                                 if p.isdigit()), default=None)
            if best is not None and (folder / best.text.strip()).is_file():
                return folder / best.text.strip()
        except (ET.ParseError, ValueError, AttributeError):
            pass
    for name in ("model.sdf", f"{folder.name}.sdf"):
        if (folder / name).is_file():
            return folder / name
    return None


def model_search_path(src: Path) -> list[Path]:
    out = []
    for var in MODEL_PATH_VARS:
        out += [Path(p) for p in os.environ.get(var, "").split(os.pathsep) if p]
    out += [src.parent, src.parent.parent]
    return out


def resolve_uri(uri: str, ctx: _Ctx, where: str, base: Path) -> Path | None:
    """model://NAME/rest, file://path, an absolute or a relative path -> a local path (None: Fuel)."""
    uri = uri.strip()
    if uri.startswith(("http://", "https://")):
        return None
    if uri.startswith("model://"):
        name, _, rest = uri[len("model://"):].partition("/")
        for root in model_search_path(ctx.src):
            cand = root / name
            if cand.is_dir():
                return cand / rest if rest else cand
        raise ConfigError(ctx.file, where, f"cannot find {uri!r}: no folder {name!r} in "
                                           f"{', '.join(MODEL_PATH_VARS)} or beside the source")
    if uri.startswith("file://"):
        uri = uri[len("file://"):]
    p = Path(uri)
    return p if p.is_absolute() else base / p


def read_sdf(path: Path, file: str):
    root = xml_root(path, file)
    if root.tag != "sdf":
        raise ConfigError(file, "", f"not an SDF file (root element <{root.tag}>, expected <sdf>)")
    version = root.get("version", "")
    if version not in SUPPORTED_VERSIONS:
        raise ConfigError(file, "sdf.version", f"SDF version {version!r} is not supported "
                                               f"(supported: {', '.join(SUPPORTED_VERSIONS)})")
    return root


# ---------------------------------------------------------------------------- import
def import_sdf(src: Path, geometry: str = "visual") -> Imported:
    """Read the SDF world or model at ``src`` (a file, or a model folder with model.config)."""
    file = str(src)
    if src.is_dir():
        found = _find_sdf_in_model_folder(src)
        if found is None:
            raise ConfigError(file, "", "a folder must be a model folder (model.config or model.sdf)")
        src = found
        file = str(src)
    ctx = _Ctx(src, file, geometry)
    ctx.world_tf = np.eye(4)
    root = read_sdf(src, file)
    worlds = root.findall("world")
    if worlds:
        world = worlds[0]
        if len(worlds) > 1:
            ctx.out.skipped["world"] += len(worlds) - 1
        _world_fields(ctx, world)
        for el in world:
            if el.tag == "model":
                _model(ctx, el, np.eye(4), "world", src.parent, el.get("name", "model"), static=False)
            elif el.tag == "include":
                _include(ctx, el, np.eye(4), "world", src.parent)
            elif el.tag not in ("spherical_coordinates", "magnetic_field"):
                ctx.out.skipped[el.tag] += 1
    else:
        models = root.findall("model")
        if not models:
            raise ConfigError(file, "sdf", "no <world> or <model> in the file")
        for el in models:
            _model(ctx, el, np.eye(4), "sdf", src.parent, el.get("name", "model"), static=False)
    if not ctx.out.meshes:
        raise ConfigError(file, "", f"no {geometry} geometry that wmr-sense can import"
                                    + (f" ({'; '.join(ctx.out.summary_lines())})" if ctx.out.skipped else ""))
    return ctx.out


def _world_fields(ctx: _Ctx, world) -> None:
    sc = world.find("spherical_coordinates")
    if sc is not None:
        def num(tag, default=0.0):
            e = sc.find(tag)
            return float(e.text) if e is not None and e.text and e.text.strip() else default

        frame = (sc.findtext("world_frame_orientation") or "ENU").strip()
        if frame != "ENU":
            ctx.out.skipped[f"world_frame_orientation {frame}"] += 1
        ctx.out.geodetic_origin = {"lat_deg": num("latitude_deg"), "lon_deg": num("longitude_deg"),
                                   "alt_m": num("elevation")}
    mf = world.findtext("magnetic_field")
    if mf and mf.strip():
        bx, by, bz = (float(v) for v in mf.split())          # tesla, ENU world frame
        strength = math.sqrt(bx * bx + by * by + bz * bz) * 1e6
        if strength > 0:
            ctx.out.magnetic_field = {"declination_deg": round(math.degrees(math.atan2(bx, by)), 6),
                                      "inclination_deg": round(math.degrees(math.atan2(-bz, math.hypot(bx, by))), 6),
                                      "strength_uT": round(strength, 6)}


def _include(ctx: _Ctx, inc, parent_tf: np.ndarray, where: str, base: Path) -> None:
    uri = (inc.findtext("uri") or "").strip()
    where = f"{where}.include[{uri}]"
    path = resolve_uri(uri, ctx, where, base)
    if path is None:
        ctx.out.skipped["fuel"] += 1
        return
    sdf = _find_sdf_in_model_folder(path) if path.is_dir() else path
    if sdf is None or not sdf.is_file():
        raise ConfigError(ctx.file, where, f"the included model {uri!r} has no SDF file ({path})")
    ctx.depth += 1
    if ctx.depth > 16:
        raise ConfigError(ctx.file, where, "includes nest deeper than 16 (an include cycle?)")
    root = read_sdf(sdf, str(sdf))
    model = root.find("model")
    if model is None:
        raise ConfigError(str(sdf), "sdf", "an included file must hold a <model>")
    pose_el = inc.find("pose")
    model_pose = parse_pose(pose_el, ctx.file, where) if pose_el is not None else parse_pose(model.find("pose"),
                                                                                          str(sdf), where)
    name = (inc.findtext("name") or model.get("name", "model")).strip()
    static = (inc.findtext("static") or "").strip().lower() in ("true", "1")
    _model(ctx, model, parent_tf @ model_pose, where, sdf.parent, name, static, pose_given=True)
    ctx.depth -= 1


def _model(ctx: _Ctx, model, parent_tf: np.ndarray, where: str, base: Path, name: str, static: bool,
           pose_given: bool = False) -> None:
    where = f"{where}.model[{name}]"
    if pose_given:
        tf = parent_tf
    else:
        pose_el = model.find("pose")
        rel = pose_el.get("relative_to", "") if pose_el is not None else ""
        if rel and rel != "world":
            ctx.out.skipped["model pose relative_to another model"] += 1
        tf = parent_tf @ parse_pose(pose_el, ctx.file, where)
    static = static or (model.findtext("static") or "").strip().lower() in ("true", "1")
    scope = _Scope(ctx, model, tf, where)
    moving = False
    for el in model:
        if el.tag == "link":
            link_tf = scope.frame(el.get("name", ""), where)
            lname = el.get("name", "link")
            moving |= _link(ctx, el, link_tf, f"{where}.link[{lname}]", base, f"{name}_{lname}", scope)
        elif el.tag == "model":
            sub_tf = scope.frame(el.get("name", ""), where)
            _model(ctx, el, sub_tf, where, base, f"{name}_{el.get('name', 'model')}", static, pose_given=True)
        elif el.tag == "include":
            _include(ctx, el, tf, where, base)
        elif el.tag in ("pose", "static", "frame", "self_collide", "allow_auto_disable", "enable_wind"):
            continue
        else:
            ctx.out.skipped[el.tag] += 1
    if not static and moving:
        ctx.out.skipped["not_static"] += 1


def _link(ctx: _Ctx, link, link_tf: np.ndarray, where: str, base: Path, name: str, scope: _Scope) -> bool:
    """Import the link's visual (or collision) geometry; True if it has any."""
    lname = link.get("name", "")
    found = False
    for el in link:
        if el.tag == ctx.geometry:
            pose_el = el.find("pose")
            if pose_el is not None and pose_el.get("relative_to", "").strip():
                tf = scope.resolve(pose_el, lname, where)
            else:
                tf = link_tf @ parse_pose(pose_el, ctx.file, where)
            found |= _geometry(ctx, el, tf, f"{where}.{el.tag}[{el.get('name', '')}]", base,
                               f"{name}_{el.get('name', el.tag)}")
        elif el.tag in ("visual", "collision", "pose", "inertial", "self_collide", "gravity", "kinematic",
                        "must_be_base_link", "velocity_decay", "enable_wind"):
            continue
        else:
            ctx.out.skipped[el.tag] += 1
    return found


def _floats(el, tag, n, ctx, where, default=None):
    text = el.findtext(tag)
    if text is None or not text.strip():
        if default is not None:
            return default
        raise ConfigError(ctx.file, f"{where}.{tag}", "missing")
    try:
        v = [float(x) for x in text.split()]
    except ValueError:
        raise ConfigError(ctx.file, f"{where}.{tag}", f"must hold numbers, got {text.strip()[:40]!r}") from None
    if len(v) != n or not all(math.isfinite(a) for a in v):
        raise ConfigError(ctx.file, f"{where}.{tag}", f"needs {n} finite numbers")
    if tag in ("size", "radius", "length", "scale") and any(a <= 0 for a in v):
        raise ConfigError(ctx.file, f"{where}.{tag}", "must be positive")
    return v


def _geometry(ctx: _Ctx, el, tf: np.ndarray, where: str, base: Path, name: str) -> bool:
    geom = el.find("geometry")
    if geom is None or len(geom) == 0:
        ctx.out.skipped[f"{el.tag} without geometry"] += 1
        return False
    g = geom[0]
    entry: dict = {"name": ctx.out.unique(name)}
    obstacle = True
    scale = None
    file_color = None
    gw = f"{where}.geometry.{g.tag}"
    if g.tag == "box":
        entry["box"] = {"size": _floats(g, "size", 3, ctx, gw)}
    elif g.tag == "cylinder":
        entry["cylinder"] = {"radius_m": _floats(g, "radius", 1, ctx, gw)[0], "length_m": _floats(g, "length", 1, ctx, gw)[0]}
    elif g.tag == "sphere":
        entry["sphere"] = {"radius_m": _floats(g, "radius", 1, ctx, gw)[0]}
    elif g.tag == "plane":
        normal = _floats(g, "normal", 3, ctx, gw, [0.0, 0.0, 1.0])
        size = _floats(g, "size", 2, ctx, gw, [100.0, 100.0])
        entry["plane"] = {"size": size, "normal": normal}
        n_world = tf[:3, :3] @ np.asarray(normal) / np.linalg.norm(normal)
        obstacle = not n_world[2] > 0.9                       # a floor: the body rolls on it
    elif g.tag == "mesh":
        uri = (g.findtext("uri") or "").strip()
        path = resolve_uri(uri, ctx, f"{gw}.uri", base)
        if path is None:
            ctx.out.skipped["fuel"] += 1
            return False
        if not path.is_file():
            raise ConfigError(ctx.file, f"{gw}.uri", f"mesh {uri!r} not found ({path})")
        if g.find("submesh") is not None:
            ctx.out.skipped["submesh"] += 1
        path = path.resolve()                                  # one copy per file, however it is named
        target = ctx.out.copies.get(path)
        if target is None:
            stem, k = path.stem, 1
            target = f"meshes/{stem}{path.suffix.lower()}"
            while target in ctx.out.copies.values():
                k += 1
                target = f"meshes/{stem}_{k}{path.suffix.lower()}"
            ctx.out.copies[path] = target
        entry["file"] = target
        if el.find("material") is None:                       # the mesh file's own colour (COLLADA, OBJ+MTL, glTF)
            from ..world.meshio import load_mesh_file
            file_color = load_mesh_file(path, ctx.file, f"{gw}.uri", want_color=True).color
        s = _floats(g, "scale", 3, ctx, gw, [1.0, 1.0, 1.0])
        scale = s[0] if s[0] == s[1] == s[2] else s
    else:
        ctx.out.skipped[g.tag] += 1
        return False
    entry["pose"] = {"xyz": [round(float(c), 12) + 0.0 for c in tf[:3, 3]], "rpy_deg": rpy_deg(tf[:3, :3])}
    if scale is not None and scale != 1.0:
        entry["scale"] = scale
    entry["material"] = _material(ctx, el.find("material"), el.findtext("transparency"), file_color)
    if not obstacle:
        entry["obstacle"] = False
    ctx.out.meshes.append(entry)
    return True


# ---------------------------------------------------------------------------- materials
GAZEBO_SCRIPT_COLOURS = {
    "Gazebo/White": (1.0, 1.0, 1.0), "Gazebo/Grey": (0.7, 0.7, 0.7), "Gazebo/Gray": (0.7, 0.7, 0.7),
    "Gazebo/DarkGrey": (0.175, 0.175, 0.175), "Gazebo/Black": (0.0, 0.0, 0.0), "Gazebo/Red": (1.0, 0.0, 0.0),
    "Gazebo/Green": (0.0, 1.0, 0.0), "Gazebo/Blue": (0.0, 0.0, 1.0), "Gazebo/Yellow": (1.0, 1.0, 0.0),
    "Gazebo/Orange": (1.0, 0.5088, 0.0468), "Gazebo/Wood": (0.5, 0.35, 0.2), "Gazebo/Bricks": (0.6, 0.3, 0.2),
}


def material_from_visual(diffuse, specular=None, transparency: float = 0.0) -> dict:
    """A world material from a visual's appearance (docs/worlds.md, "Materials from colours").

    - colour: the diffuse colour;
    - laser reflectivity and IR reflectance: the mean of the diffuse channels, at least 0.05
      (dark surfaces absorb the near infrared of lasers and IR rangers, light ones return it);
    - sonar: diffuse, unless the surface is glass (transparency >= 0.5: specular, critical angle
      12 deg, laser reflectivity 0.05) or polished (mean specular >= 0.5: specular, 30 deg).
    """
    rgb = tuple(float(min(1.0, max(0.0, c))) for c in diffuse[:3])
    brightness = max(0.05, round(sum(rgb) / 3.0, 4))
    m = {"color": [round(c, 4) for c in rgb], "laser": {"reflectivity": brightness}, "ir": {"reflectance": brightness}}
    if transparency >= 0.5:
        m["sonar"] = {"surface": "specular", "critical_angle_deg": 12.0}
        m["laser"] = {"reflectivity": 0.05}
    elif specular is not None and sum(specular[:3]) / 3.0 >= 0.5:
        m["sonar"] = {"surface": "specular", "critical_angle_deg": 30.0}
    return m


def _material(ctx: _Ctx, mat, transparency_text, file_color=None) -> str:
    diffuse, specular, label = None, None, None
    if mat is not None:
        for tag in ("diffuse", "ambient"):
            text = mat.findtext(tag)
            if text and text.strip():
                try:
                    diffuse = [float(x) for x in text.split()]
                except ValueError:
                    diffuse = None
                break
        text = mat.findtext("specular")
        if text and text.strip():
            try:
                specular = [float(x) for x in text.split()]
            except ValueError:
                specular = None
        script = mat.findtext("script/name")
        if script and script.strip():
            label = script.strip()
            if diffuse is None:
                diffuse = GAZEBO_SCRIPT_COLOURS.get(label)
                if diffuse is None:
                    ctx.out.skipped[f"material script {label}"] += 1
    if diffuse is None:
        diffuse = file_color if file_color is not None else (0.7, 0.7, 0.7)
    try:
        transparency = float(transparency_text) if transparency_text and transparency_text.strip() else 0.0
    except ValueError:
        transparency = 0.0
    if len(diffuse) == 4 and diffuse[3] < 1.0:                 # an alpha below 1: see-through as well
        transparency = max(transparency, 1.0 - diffuse[3])
    m = material_from_visual(diffuse, specular, transparency)
    key = repr(sorted(m.items()))
    for name, existing in ctx.out.materials.items():
        if repr(sorted(existing.items())) == key:
            return name
    base = label.replace("/", "_").lower() if label else "rgb_" + "".join(f"{int(round(c * 255)):02x}" for c in m["color"])
    name = base
    k = 1
    while name in ctx.out.materials:
        k += 1
        name = f"{base}_{k}"
    ctx.out.materials[name] = m
    return name
