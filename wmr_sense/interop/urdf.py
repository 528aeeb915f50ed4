"""URDF differential-drive robots -> a robot file (geometry, footprint, named sensor mounts).

- Drive wheels: the ``continuous`` (or ``revolute``) joints whose child link has a cylinder
  collision (or visual) geometry, one on each side (joint y > 0 and y < 0 in the base frame) at the
  same x; a sphere-shaped wheel is a caster and is ignored.  Wheel radius: the cylinder's radius;
  half track: half the distance between the two wheel joints.
- The robot's body frame (wmr-sense's): on the floor under the middle of the axle, x forward.
- Footprint: the collision geometry of the base link (``base_link`` if present, else the root):
  a box gives a box footprint, a cylinder or sphere a circle; height: its top above the floor.
- Limits: the wheel joints' ``<limit velocity>`` (the smaller) as ``wheel_speed_rad_s``.
- Mounts: every link fixed to the base (through fixed joints only), except the wheels, with its
  pose in the body frame (xyz m, rpy deg), named by the link: a scenario mounts a sensor there
  with ``mount: {frame: base_scan}``.

The XML is read with the standard library (the URDF elements robot/link/joint/origin/axis/
collision/visual/geometry, as yourdfpy and urdfpy read them); xacro files must be expanded first.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..geometry import se3
from .common import rpy_deg, xml_root


@dataclass
class Link:
    name: str
    collisions: list = field(default_factory=list)    # (origin 4x4, geometry element)
    visuals: list = field(default_factory=list)


@dataclass
class Joint:
    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray
    velocity: float | None = None        # <limit velocity> (rad/s for a wheel), if given


def _origin(el, file: str, where: str) -> np.ndarray:
    if el is None:
        return np.eye(4)
    try:
        xyz = [float(v) for v in el.get("xyz", "0 0 0").split()]
        rpy = [float(v) for v in el.get("rpy", "0 0 0").split()]
    except ValueError:
        raise ConfigError(file, where, "<origin> xyz and rpy must be numbers") from None
    if len(xyz) != 3 or len(rpy) != 3 or not all(math.isfinite(v) for v in xyz + rpy):
        raise ConfigError(file, where, "<origin> needs xyz and rpy of 3 finite numbers each")
    return se3(xyz, tuple(rpy))


def read_urdf(path: Path) -> tuple[str, dict[str, Link], list[Joint]]:
    file = str(path)
    root = xml_root(path, file)
    if root.tag != "robot":
        raise ConfigError(file, "", f"not a URDF file (root element <{root.tag}>, expected <robot>)"
                                    + (" (expand xacro files first)" if "xacro" in root.tag else ""))
    links: dict[str, Link] = {}
    for el in root.findall("link"):
        name = el.get("name", "")
        link = Link(name)
        for kind, bucket in (("collision", link.collisions), ("visual", link.visuals)):
            for i, g in enumerate(el.findall(kind)):
                geom = g.find("geometry")
                if geom is not None and len(geom):
                    bucket.append((_origin(g.find("origin"), file, f"link[{name}].{kind}[{i}].origin"), geom[0]))
        links[name] = link
    joints = []
    for el in root.findall("joint"):
        name = el.get("name", "")
        parent, child = el.find("parent"), el.find("child")
        if parent is None or child is None:
            raise ConfigError(file, f"joint[{name}]", "a joint needs <parent link=...> and <child link=...>")
        j = Joint(name, el.get("type", ""), parent.get("link", ""), child.get("link", ""),
                  _origin(el.find("origin"), file, f"joint[{name}].origin"))
        limit = el.find("limit")
        if limit is not None and limit.get("velocity") is not None:
            j.velocity = _num(limit, "velocity", file, f"joint[{name}].limit")
        for end in (j.parent, j.child):
            if end not in links:
                raise ConfigError(file, f"joint[{name}]", f"names an unknown link {end!r}")
        joints.append(j)
    if not links:
        raise ConfigError(file, "robot", "no <link> in the file")
    return root.get("name", path.stem), links, joints


def _num(g, attr, file, where) -> float:
    try:
        v = float(g.get(attr, ""))
    except ValueError:
        raise ConfigError(file, where, f"<{g.tag} {attr}=...> must be a number") from None
    if not (math.isfinite(v) and v > 0):
        raise ConfigError(file, where, f"<{g.tag} {attr}=...> must be positive")
    return v


def import_urdf(path: Path) -> dict:
    """The robot file's data for the URDF at ``path`` (a differential drive)."""
    file = str(path)
    name, links, joints = read_urdf(path)
    children = {j.child for j in joints}
    roots = [n for n in links if n not in children]
    if len(roots) != 1:
        raise ConfigError(file, "robot", f"the links must form one tree (roots: {', '.join(roots) or 'none'})")
    # world pose of every link relative to the root
    pose = {roots[0]: np.eye(4)}
    pending = list(joints)
    while pending:
        progressed = False
        for j in list(pending):
            if j.parent in pose:
                pose[j.child] = pose[j.parent] @ j.origin
                pending.remove(j)
                progressed = True
        if not progressed:
            raise ConfigError(file, "robot", "the joints form a cycle")
    base = "base_link" if "base_link" in links else roots[0]
    to_base = np.linalg.inv(pose[base])
    # drive wheels
    wheels = []
    for j in joints:
        if j.type not in ("continuous", "revolute"):
            continue
        link = links[j.child]
        geoms = link.collisions or link.visuals
        cyl = [g for _, g in geoms if g.tag == "cylinder"]
        if cyl:
            r = _num(cyl[0], "radius", file, f"link[{link.name}].cylinder")
            wheels.append((j, link, r, (to_base @ pose[j.child])[:3, 3]))
    left = [w for w in wheels if w[3][1] > 1e-6]
    right = [w for w in wheels if w[3][1] < -1e-6]
    if len(left) != 1 or len(right) != 1:
        raise ConfigError(file, "robot", f"a differential drive needs one cylinder wheel on each side on a "
                                         f"continuous joint; found {len(left)} left, {len(right)} right "
                                         f"({', '.join(w[0].name for w in wheels) or 'none'})")
    (jl, _, rl, pl), (jr, _, rr, pr) = left[0], right[0]
    if abs(rl - rr) > 1e-6 or abs(pl[0] - pr[0]) > 1e-6 or abs(pl[2] - pr[2]) > 1e-6:
        raise ConfigError(file, f"joint[{jl.name}]", f"the wheels {jl.name} and {jr.name} must share radius, x and z "
                                                     f"(an axle): radii {rl:g}/{rr:g} m, x {pl[0]:g}/{pr[0]:g} m")
    radius = rl
    half_track = abs(pl[1] - pr[1]) / 2.0
    body = np.eye(4)                          # wmr-sense body frame in base coordinates
    body[:3, 3] = [(pl[0] + pr[0]) / 2, (pl[1] + pr[1]) / 2, pl[2] - radius]
    from_body = np.linalg.inv(body)
    footprint = _footprint(file, links[base], from_body)
    wheel_links = {jl.child, jr.child}
    mounts = {}
    fixed_children: dict[str, list] = {}
    for j in joints:
        fixed_children.setdefault(j.parent, []).append(j)
    stack = [base]
    while stack:
        parent = stack.pop()
        for j in fixed_children.get(parent, []):
            if j.type != "fixed" or j.child in wheel_links:
                continue
            tf = from_body @ to_base @ pose[j.child]
            mounts[j.child] = {"xyz": [round(float(c), 9) + 0.0 for c in tf[:3, 3]], "rpy_deg": rpy_deg(tf[:3, :3])}
            stack.append(j.child)
    out = {"name": name, "model": "diff_drive",
           "geometry": {"wheel_radius_m": round(float(radius), 9), "half_track_m": round(float(half_track), 9)},
           "footprint": footprint, "mounts": mounts, "wheels": [jl.name, jr.name]}
    speeds = [j.velocity for j in (jl, jr) if j.velocity is not None]
    if speeds:                                  # the slower wheel's <limit velocity> bounds both
        out["limits"] = {"wheel_speed_rad_s": float(min(speeds))}
    return out


def _footprint(file: str, link: Link, from_body: np.ndarray) -> dict:
    geoms = link.collisions or link.visuals
    prims = [(o, g) for o, g in geoms if g.tag in ("box", "cylinder", "sphere")]
    if not prims:
        raise ConfigError(file, f"link[{link.name}]", "the base link needs a box, cylinder or sphere collision "
                                                      "geometry for the footprint")
    origin, g = prims[0]
    tf = from_body @ origin
    where = f"link[{link.name}].collision"
    if g.tag == "box":
        try:
            sx, sy, sz = (float(v) for v in g.get("size", "").split())
        except ValueError:
            raise ConfigError(file, f"{where}.box", "size must be 3 numbers") from None
        if min(sx, sy, sz) <= 0:
            raise ConfigError(file, f"{where}.box", "size must be positive")
        yaw = math.atan2(tf[1, 0], tf[0, 0])
        if abs(math.sin(2 * yaw)) > 1e-6:
            raise ConfigError(file, f"{where}.origin", "a box footprint must be aligned with the body axes")
        if abs(math.sin(yaw)) > 0.5:
            sx, sy = sy, sx
        out = {"shape": "box", "length_m": float(sx), "width_m": float(sy), "height_m": None}
        top = tf[2, 3] + sz / 2
    else:
        r = _num(g, "radius", file, f"{where}.{g.tag}")
        half = _num(g, "length", file, f"{where}.cylinder") / 2 if g.tag == "cylinder" else r
        out = {"shape": "circle", "radius_m": r, "height_m": None}
        top = tf[2, 3] + half
    if not top > 0:
        raise ConfigError(file, where, "the base collision lies below the floor")
    out["height_m"] = round(float(top), 9)
    out["offset_x_m"] = round(float(tf[0, 3]), 9) + 0.0
    return out
