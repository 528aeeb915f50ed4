"""Rebuild the noise-identification figures in docs/img: each gyro preset simulated at rest with the
project's own gyro model, written as a CSV log and identified with ``wmr-sense noise-id`` (as a user
would with a log of their own), the preset's declared terms drawn over the identified curve, the
table and the written spec kept beside the plot; a sonar log at 10 distances for the range plot.

    python docs/make_noise_id_figures.py                     (about 3 minutes on a quiet machine)
    python docs/make_noise_id_figures.py --gyros             (the two gyro figures only)
    python docs/make_noise_id_figures.py --heading-growth    (the study's 60 runs: about 20 minutes)
"""
from __future__ import annotations

import csv
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from wmr_sense.cli import main  # noqa: E402
from wmr_sense.config import load_yaml  # noqa: E402
from wmr_sense.noise_id.simulate import static_rate_log  # noqa: E402
from wmr_sense.sensors.loader import sensor_from_dict  # noqa: E402

LOGS = {"gyro_mems": (None, 2.0), "gyro_fog": (1.0, 60.0)}      # as tests/test_noise_id_presets.py


RATE_PIECES = ("white_density", "gauss_markov", "bias_instability", "random_walk")


def declared_figure(idn, sensor, title: str):
    """The identification's Allan plot with the preset's declared terms drawn over it: the closed
    form N^2/tau + (bias instability of B over its flat range) + K^2 tau / 3 of the file."""
    from wmr_sense.noise_id.plots import allan_figure
    from wmr_sense.noise_id.units import arw_deg_per_sqrt_h, rate_deg_per_h

    spec = sensor.spec
    fig = allan_figure(idn, title)
    ax = fig.axes[0]
    tau = np.geomspace(idn.curve.tau_s[0], idn.curve.tau_s[-1], 200)
    pieces = [p for p in sensor.noise.pieces if p.spec.type in RATE_PIECES]
    declared = np.sqrt(sum(p.allan_variance(tau) for p in pieces))
    lo, hi = spec.bias_instability_tau_s
    ax.loglog(tau, declared, ":", color="C5", lw=2.2,
              label=f"declared: N {arw_deg_per_sqrt_h(spec.arw_rad_per_sqrt_s):.3g} deg/sqrt(h), "
                    f"B {rate_deg_per_h(spec.bias_instability_rad_s):.3g} deg/h flat {lo:g}-{hi:g} s, "
                    f"K {spec.rrw_rad_s_per_sqrt_s:.3g} rad/s/sqrt(s)")
    ax.legend(fontsize=7, loc="best")
    return fig


def gyro_figure(name: str, work: Path) -> None:
    from wmr_sense.noise_id.allan import identify
    from wmr_sense.outputs import figure_png

    data = load_yaml(ROOT / "sensors" / f"{name}.yaml")
    rate, hours = LOGS[name]
    if rate is not None:
        data["rate_hz"] = rate
    sensor = sensor_from_dict(name, data, name, "")
    t, x = static_rate_log(sensor, hours * 3600.0, seed=1)
    log = work / f"{name}_static.csv"
    with open(log, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time_s", "gyro_z"])
        w.writerows([f"{a:.6f}", f"{b:.17g}"] for a, b in zip(t, x))
    out = work / name
    assert main(["noise-id", str(log), "--sensor", "gyro", "--out", str(out), "--quiet"]) == 0
    shutil.copy(out / "terms.csv", ROOT / "docs" / "img" / f"noise_id_{name}_terms.csv")
    shutil.copy(out / "gyro.yaml", ROOT / "docs" / "img" / f"noise_id_{name}_identified.yaml")
    idn = identify(x, sensor.spec.rate_hz)
    title = f"{name}: {hours:g} h static log at {sensor.spec.rate_hz:g} Hz (seed 1), identified and declared"
    (ROOT / "docs" / "img" / f"noise_id_{name}.png").write_bytes(figure_png(declared_figure(idn, sensor, title)))


def sonar_figure(work: Path) -> None:
    sys.path.insert(0, str(ROOT / "tests"))
    from range_helpers import calibration, rng, sensor, truth

    world, s = calibration(), sensor("sonar_polaroid", z=0.5)
    g = rng(3)
    s.reset(g)
    log = work / "sonar_static.csv"
    with open(log, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["distance_m", "range_m", "valid"])
        for d in np.linspace(0.5, 4.5, 10):
            for _ in range(150):
                m = s.measure(truth(5.0 - d, 0.0, 0.0), world, g)
                w.writerow([f"{d:.3f}", f"{float(m.value):.4f}", int(m.valid)])
    out = work / "sonar"
    assert main(["noise-id", str(log), "--sensor", "sonar", "--out", str(out)]) == 0
    shutil.copy(out / "ranges.png", ROOT / "docs" / "img" / "noise_id_sonar_polaroid.png")


def heading_growth_figure() -> None:
    from wmr_sense.noise_id.heading_growth import growth_figure, heading_variance, study_heading_errors
    from wmr_sense.outputs import figure_png

    points = study_heading_errors(str(ROOT / "studies" / "gyro_heading_growth.yaml"))
    for p in points:
        end = np.sqrt(heading_variance(p.time_s[-1:], p.spec))[0]
        lo, hi = p.mc_band()
        print(f"{p.label}: sigma_psi({p.time_s[-1]:g} s) Monte-Carlo {np.degrees(p.mc_sigma()[-1]):.4g} deg "
              f"(95 % {np.degrees(lo[-1]):.4g}-{np.degrees(hi[-1]):.4g}), closed form {np.degrees(end):.4g} deg")
    fig = growth_figure(points, "gyro-only heading error: Monte-Carlo spread and closed form")
    (ROOT / "docs" / "img" / "noise_id_heading_growth.png").write_bytes(figure_png(fig))


if __name__ == "__main__":
    if sys.argv[1:] == ["--heading-growth"]:
        heading_growth_figure()
        sys.exit(0)
    with tempfile.TemporaryDirectory() as tmp:
        for name in LOGS:
            gyro_figure(name, Path(tmp))
        if sys.argv[1:] != ["--gyros"]:
            sonar_figure(Path(tmp))
