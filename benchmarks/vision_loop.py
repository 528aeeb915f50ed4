"""Vision in the loop: what rendering costs inside the closed loop of each vision scenario.

    python benchmarks/vision_loop.py [--duration 4] [--scenario NAME ...]

Per scenario (scenarios/vision_*.yaml, run for ``--duration`` simulated seconds): the loop's wall
time, the wall time its feature cameras spent rendering the same frames, the ratio loop time /
render time (1.0 would mean everything but rendering is free), the frames rendered and the
real-time factor (simulated / wall time).  For the omni servo it also renders the same frames
with the whole omnidirectional image instead of the view's window (``window: false``) and prints
the render-time ratio whole / window.  The machine's steal share is printed with the figures.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))          # this tree first (an editable install may point elsewhere)
sys.path.insert(0, str(ROOT / "benchmarks"))

from machine import cpu_ticks, steal_share          # noqa: E402
from wmr_sense.sim.loop import run_loop            # noqa: E402
from wmr_sense.sim.scenario import load_scenario   # noqa: E402

SCENARIOS = ("vision_line_following", "vision_omni_servo", "vision_omni_line_hyperbolic",
             "vision_omni_line_parabolic")


def measure(name: str, duration: float, overrides: dict | None = None) -> dict:
    sc = load_scenario(ROOT / "scenarios" / f"{name}.yaml", {"duration_s": duration, **(overrides or {})})
    cams = [s for s in sc.sensors.values() if hasattr(s, "render_time_s")]
    t0 = time.perf_counter()
    result = run_loop(sc)
    loop = time.perf_counter() - t0
    render = sum(s.render_time_s for s in cams)
    frames = sum(s.frames for s in cams)
    return {"loop_s": loop, "render_s": render, "frames": frames, "sim_s": result.sim_time_s}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=4.0)
    ap.add_argument("--scenario", action="append", choices=SCENARIOS)
    args = ap.parse_args()
    before = cpu_ticks()
    for name in args.scenario or SCENARIOS:
        measure(name, 0.2)                 # warm-up: imports, compiled loops, world tables
        m = measure(name, args.duration)
        print(f"{name:30s} loop {m['loop_s']:6.2f} s | render {m['render_s']:6.2f} s ({m['frames']} frames, "
              f"{1e3 * m['render_s'] / max(m['frames'], 1):5.1f} ms each) | loop / render "
              f"{m['loop_s'] / max(m['render_s'], 1e-9):4.2f} | real-time factor {m['sim_s'] / m['loop_s']:5.2f}")
        if name == "vision_omni_servo":
            whole = measure(name, args.duration, {"sensors.omni.overrides.features.window": False})
            print(f"{'  ... whole omni image':30s} loop {whole['loop_s']:6.2f} s | render {whole['render_s']:6.2f} s "
                  f"({1e3 * whole['render_s'] / max(whole['frames'], 1):5.1f} ms each) | render whole / window "
                  f"{whole['render_s'] / max(m['render_s'], 1e-9):4.2f}")
    print(f"steal share during the runs: {100 * steal_share(before, cpu_ticks()):.1f} %")


if __name__ == "__main__":
    main()
