"""``wmr-sense import-world SRC --out DIR``: a Gazebo SDF world or model (a .sdf/.world file or a
model folder), or a ROS occupancy-grid map (map.yaml + image), as an editable world folder
(world.yaml and meshes/).  Unsupported elements are listed, one line per kind."""
from __future__ import annotations

import shutil
from pathlib import Path

import yaml

from ..errors import ConfigError
from ..progress import Progress, add_arguments, files_in

CLI = "<command line>"


def register(sub) -> None:
    p = sub.add_parser("import-world", help="import a Gazebo SDF world/model or a ROS occupancy map as a world folder")
    p.add_argument("src", metavar="SRC", help="an SDF file (.sdf, .world), a model folder, or a map_server map.yaml")
    p.add_argument("--out", required=True, help="the world folder to write (world.yaml, meshes/)")
    p.add_argument("--name", default=None, help="the world's name (default: the SDF world's or the map's)")
    p.add_argument("--geometry", choices=("visual", "collision"), default="visual",
                   help="SDF: import the links' visuals (what cameras and lidars see, default) or collisions")
    p.add_argument("--wall-height", type=float, default=2.5, metavar="M",
                   help="occupancy maps: height of the walls extruded from occupied cells (m, default 2.5)")
    add_arguments(p, plots=False)
    p.set_defaults(func=run)


def _header(src: Path, lines: list[str]) -> str:
    text = [f"# Imported by wmr-sense import-world from {src.name}.", "# Edit freely: materials, poses, obstacle flags."]
    text += [f"# {line}" for line in lines]
    return "\n".join(text) + "\n\n"


def _from_sdf(src: Path, args):
    from ..interop.sdf import import_sdf

    imp = import_sdf(src, args.geometry)
    name = args.name
    if name is None:
        import xml.etree.ElementTree as ET

        try:
            root = ET.parse(src if src.is_file() else next(src.glob("*.sdf"))).getroot()
            el = root.find("world") if root.find("world") is not None else root.find("model")
            name = el.get("name") if el is not None else None
        except (ET.ParseError, StopIteration, OSError):
            name = None
    data = {"name": name or src.stem, "description": f"imported from {src.name}", "materials": imp.materials,
            "meshes": imp.meshes}
    if imp.geodetic_origin:
        data["geodetic_origin"] = imp.geodetic_origin
    if imp.magnetic_field:
        data["magnetic_field"] = imp.magnetic_field
    return data, imp.copies, imp.summary_lines(), None


def _from_map(src: Path, args):
    from ..interop.occupancy_map import floor_entry, read_map, walls_mesh

    if not args.wall_height > 0:
        raise ConfigError(CLI, "--wall-height", "must be a positive number of metres")
    m = read_map(src)
    mesh = walls_mesh(m, args.wall_height)
    meshes = [floor_entry(m)]
    if mesh is not None:
        meshes.append({"name": "walls", "file": "meshes/walls.ply", "material": "wall"})
    data = {"name": args.name or src.stem, "description": f"occupancy map {src.name} extruded to "
                                                         f"{args.wall_height:g} m walls",
            "indoor": True,
            "materials": {"floor": {"color": [0.6, 0.6, 0.6]}, "wall": {"color": [0.85, 0.85, 0.8]}},
            "meshes": meshes}
    return data, {}, [], mesh


def run(args) -> int:
    from ..outputs import check_folder

    src = Path(args.src)
    if not src.exists():
        raise ConfigError(args.src, "SRC", "no such file or folder")
    out = check_folder(args.out)
    is_map = src.is_file() and src.suffix.lower() in (".yaml", ".yml")
    progress = Progress("import-world", args.quiet)
    with progress.phase(f"importing {src.name}"):      # every bad input stops in here
        data, copies, lines, walls = (_from_map if is_map else _from_sdf)(src, args)
        _write(src, out, data, copies, lines, walls, args)
    print(f"imported {len(data['meshes'])} pieces and {len(data['materials'])} materials into {out / 'world.yaml'}")
    for line in lines:
        print(line)
    progress.wrote(files_in(out))
    progress.list_files()
    return 0


def _write(src: Path, out: Path, data, copies, lines, walls, args) -> None:
    """The world folder, swapped in only once its world.yaml loads."""
    from ..outputs import replacing_folder
    from ..world import World

    with replacing_folder(out, "import-world") as tmp:
        if copies or walls is not None:
            (tmp / "meshes").mkdir()
        for source, target in copies.items():
            shutil.copy2(source, tmp / target)
            mtl = source.with_suffix(".mtl")
            if source.suffix.lower() == ".obj" and mtl.is_file():
                shutil.copy2(mtl, (tmp / target).with_suffix(".mtl"))
        if walls is not None:
            walls.export(tmp / "meshes" / "walls.ply")
        world_file = tmp / "world.yaml"
        world_file.write_text(_header(src, lines) + yaml.safe_dump(data, sort_keys=False, default_flow_style=None))
        try:
            World.load(world_file)                 # what was written loads (or nothing is swapped in)
        except ConfigError as exc:
            raise ConfigError(args.src, exc.field, f"the imported world does not load: {exc.message}") from None
