"""Top-down picture of range sensing: the world cut at the sensors' height, every ray of every
ray-cast sensor (sonar cone rays, laser beams, IR rays) to its hit, and each reported reading.

The readings are taken exactly as ``Sensor.measure`` takes them (same request, same cast, same
random stream), so the picture shows what ``wmr-sense sense`` prints.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

from ..outputs import figure_png, write_png  # noqa: E402
from ..sensors.base import RaySensor  # noqa: E402
from .trajectory import draw_world  # noqa: E402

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
    limit = min(float(req.max_range), float(getattr(sensor.spec, "max_range_m", np.inf)), _scene_size(world))
    seen = hits.hit & (hits.distance <= limit)
    end = o + d * np.where(seen, hits.distance, limit)[:, None]
    return np.stack([o[:, :2], end[:, :2]], axis=1), seen, m


def _scene_size(world) -> float:
    b = world.bounds
    return float(np.linalg.norm(b[1, :2] - b[0, :2]))


def plot_range_sensing(path: str | Path, world, truth, sensors: dict, rngs: dict, title: str = "") -> Path:
    """Draw ``sensors`` ({name: Sensor}) at ``truth``; ``rngs`` gives each its generator.
    Returns the PNG path.  Non-ray sensors are skipped."""
    path = Path(path)
    fig, ax = plt.subplots(figsize=(9, 7), dpi=110)
    ray_sensors = {n: s for n, s in sensors.items() if isinstance(s, RaySensor)}
    heights = [s.sensor_tf(truth)[2, 3] for s in ray_sensors.values()]
    z = float(np.mean(heights)) if heights else 0.3
    draw_world(ax, world, z=min(max(z, 0.05), world.bounds[1, 2] - 0.05))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, (name, s) in enumerate(ray_sensors.items()):
        col = colours[k % len(colours)]
        segs, hit, m = sense_rays(s, truth, world, rngs[name])
        step = max(1, len(segs) // MAX_RAYS_DRAWN)
        ax.add_collection(LineCollection(segs[::step][hit[::step]], colors=col, linewidths=0.3, alpha=0.25))
        ax.add_collection(LineCollection(segs[::step][~hit[::step]], colors=col, linewidths=0.3, alpha=0.08,
                                         linestyles="dotted"))
        if hasattr(s, "reading_points"):
            pts = np.asarray(s.reading_points(m, truth)).reshape(-1, 3)
            ax.plot(pts[:, 0], pts[:, 1], ".", ms=4, color=col, label=f"{name} ({'valid' if m.valid else 'invalid'})")
        else:
            ax.plot([], [], "-", color=col, label=name)
    x, y, phi = truth.pose
    ax.annotate("", xy=(x + 0.4 * np.cos(phi), y + 0.4 * np.sin(phi)), xytext=(x, y),
                arrowprops=dict(arrowstyle="->", color="k", lw=1.5))
    ax.plot(x, y, "ko", ms=4)
    b = world.bounds
    ax.set_xlim(b[0, 0] - 0.5, b[1, 0] + 0.5)
    ax.set_ylim(b[0, 1] - 0.5, b[1, 1] + 0.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title or f"{world.name}: range sensing at ({x:.2f}, {y:.2f}, {np.degrees(phi):.1f} deg), z = {z:.2f} m")
    ax.legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    return write_png(path, figure_png(fig), "--plot")




def plot_scenario_sensing(path: str | Path, scenario, pose, only=None, seed=None) -> Path:
    """``wmr-sense sense ... --plot``: the scenario's sensors (or ``only``) at ``pose`` (x, y, yaw_deg),
    each reset on its own run stream exactly as the printed readings were taken."""
    from ..commands.sense import standing_truth
    from ..rng import component_rng

    names = [only] if only is not None else list(scenario.sensors)
    seed = scenario.spec.seed if seed is None else seed
    rngs = {}
    for name in names:
        rngs[name] = component_rng(seed, "sensor/" + name)
        scenario.sensors[name].reset(rngs[name])
    truth = standing_truth(scenario, *pose)
    return plot_range_sensing(path, scenario.world, truth, {n: scenario.sensors[n] for n in names}, rngs)


__all__ = ["plot_range_sensing", "plot_scenario_sensing", "sense_rays"]
