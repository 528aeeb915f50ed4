"""Top-down picture of range sensing: the world cut at the sensors' height, every ray of every
ray-cast sensor (sonar cone rays, laser beams, IR rays) to its hit, and each reported reading.

The readings are taken exactly as ``Sensor.measure`` takes them (same request, same cast, same
random stream), so the picture shows what ``wmr-sense sense`` prints.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.collections import LineCollection

from ..sensors.base import RaySensor
from ..sensors.ranging import RangeSpec
from . import style
from .style import SeriesColours, plt
from .trajectory import draw_world

#: Rays drawn per sensor at most (evenly thinned beyond that, so dense cones stay readable).
MAX_RAYS_DRAWN = 4000


def sense_rays(sensor: RaySensor, truth, world, rng):
    """(segments (N, 2, 2), hit mask (N,), measurement) of one ray sensor's reading; rays are
    drawn to their hit or to the sensor's maximum range."""
    req = sensor.ray_request(truth, rng)
    hits = world.cast(req.origins, req.directions, req.max_range)
    m = sensor.finish(req, hits, truth, world, rng)
    o = np.broadcast_to(req.origins, req.directions.shape)
    d = req.directions / np.linalg.norm(req.directions, axis=1, keepdims=True)
    spec_max = sensor.spec.max_range_m if isinstance(sensor.spec, RangeSpec) else np.inf
    limit = min(float(req.max_range), float(spec_max), _scene_size(world))
    seen = hits.hit & (hits.distance <= limit)
    end = o + d * np.where(seen, hits.distance, limit)[:, None]
    return np.stack([o[:, :2], end[:, :2]], axis=1), seen, m


def _scene_size(world) -> float:
    b = world.bounds
    return float(np.linalg.norm(b[1, :2] - b[0, :2]))


#: Panels by kind of sensor (type name -> group), used when more than three sensors are drawn.
GROUPS = {"sonar": "sonars", "sonar_array": "sonars", "laser_scanner": "laser scanners",
          "laser_landmarks": "laser scanners", "ir_phase": "infrared rangers", "ir_triangulation": "infrared rangers"}


def sensor_groups(sensors: dict) -> dict[str, dict]:
    """{group title: {name: sensor}}: one group for up to three sensors, else one per kind."""
    if len(sensors) <= 3:
        return {"": dict(sensors)}
    groups: dict[str, dict] = {}
    for name, s in sensors.items():
        groups.setdefault(GROUPS.get(type(s).type_name, type(s).type_name), {})[name] = s
    return groups


def plot_range_sensing(path: str | Path, world, truth, sensors: dict, rngs: dict, title: str = "",
                       fmt: str | None = None, option: str = "--plot") -> Path:
    """Draw ``sensors`` ({name: Sensor}) at ``truth``; ``rngs`` gives each its generator.  Each
    sensor has its own colour and legend entry (valid / invalid reading); more than three sensors
    are drawn one panel per kind.  Returns the path written.  Non-ray sensors are skipped."""
    ray_sensors = {n: s for n, s in sensors.items() if isinstance(s, RaySensor)}
    heights = [s.sensor_tf(truth)[2, 3] for s in ray_sensors.values()]
    z = float(np.mean(heights)) if heights else 0.3
    z = min(max(z, 0.05), world.bounds[1, 2] - 0.05)
    groups = sensor_groups(ray_sensors)
    colours = SeriesColours(ray_sensors)
    cols = min(len(groups), 2)
    rows = -(-len(groups) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(7.5 * cols, 6 * rows), squeeze=False)
    x, y, phi = truth.pose
    b = world.bounds
    for ax, (group, members) in zip(axes.ravel(), groups.items()):
        draw_world(ax, world, z=z)
        for name, s in members.items():
            col = colours[name]
            segs, hit, m = sense_rays(s, truth, world, rngs[name])
            step = max(1, len(segs) // MAX_RAYS_DRAWN)
            ax.add_collection(LineCollection(segs[::step][hit[::step]], colors=col, linewidths=0.4, alpha=0.35))
            ax.add_collection(LineCollection(segs[::step][~hit[::step]], colors=col, linewidths=0.3, alpha=0.12,
                                             linestyles="dotted"))
            state = "valid" if m.valid else "invalid"
            pts = s.reading_points(m, truth)
            if pts is not None:
                pts = np.asarray(pts).reshape(-1, 3)
                ax.plot(pts[:, 0], pts[:, 1], "o" if m.valid else "x", ms=4, color=col, mec="k", mew=0.3,
                        label=f"{name}: rays and reading ({state})")
            else:
                ax.plot([], [], "-", color=col, label=f"{name}: rays ({state})")
        ax.annotate("", xy=(x + 0.4 * np.cos(phi), y + 0.4 * np.sin(phi)), xytext=(x, y),
                    arrowprops=dict(arrowstyle="->", color="k", lw=1.5))
        ax.plot(x, y, "ko", ms=4, label="robot (heading arrow)")
        ax.set_xlim(b[0, 0] - 0.5, b[1, 0] + 0.5)
        ax.set_ylim(b[0, 1] - 0.5, b[1, 1] + 0.5)
        ax.set_aspect("equal")
        ax.set_xlabel("$x$ (m)")
        ax.set_ylabel("$y$ (m)")
        if group:
            ax.set_title(group)
        ax.legend(loc="upper right", fontsize=7)
    for ax in axes.ravel()[len(groups):]:
        ax.set_visible(False)
    fig.suptitle(title or f"{world.name}: range sensing at ({x:.2f} m, {y:.2f} m, {np.degrees(phi):.1f} deg), "
                          f"walls cut at z = {z:.2f} m", fontsize=10)
    fig.tight_layout()
    return style.save(fig, path, fmt, option)


def plot_scenario_sensing(path: str | Path, scenario, truth, only=None, seed=None, fmt: str | None = None) -> Path:
    """``wmr-sense sense ... --plot``: the scenario's sensors (or ``only``) at ``truth`` (the
    robot standing at the pose), each reset on its own run stream exactly as the printed
    readings were taken."""
    from ..rng import component_rng

    names = [only] if only is not None else list(scenario.sensors)
    seed = scenario.spec.seed if seed is None else seed
    rngs = {}
    for name in names:
        rngs[name] = component_rng(seed, "sensor/" + name)
        scenario.sensors[name].reset(rngs[name])
    x, y, phi = truth.pose
    what = (f"range sensing at ({x:.2f} m, {y:.2f} m, {np.degrees(phi):.1f} deg)")
    return plot_range_sensing(path, scenario.world, truth, {n: scenario.sensors[n] for n in names}, rngs,
                              style.title(what, scenario.spec.name, seed), fmt)


__all__ = ["plot_range_sensing", "plot_scenario_sensing", "sense_rays", "sensor_groups"]
