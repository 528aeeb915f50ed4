"""Worlds: meshes, materials, landmarks, beacons, magnetic zones; the ray caster."""
from .hits import Hits
from .schema import Material, WorldSpec
from .world import World, list_worlds, resolve_world

__all__ = ["Hits", "Material", "World", "WorldSpec", "list_worlds", "resolve_world"]
