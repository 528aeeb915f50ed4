"""``wmr-sense noise-id LOG --sensor gyro|laser|sonar|ir [--column NAME] [--rate-hz R] --out DIR``:
identify a sensor's noise from a static log (CSV, Parquet, ROS 2 bag / MCAP) and write the plot,
a table and a sensor file that reproduces the log."""
from __future__ import annotations

import csv
import hashlib
import io
import json
import math
from pathlib import Path

from ..errors import ConfigError
from ..progress import Progress, add_arguments, files_in
from ._args import CLI

SENSORS = ("gyro", "compass", "encoders", "laser", "sonar", "ir")
GYRO_COLUMNS = ("angular_velocity.z", "gyro_z", "wz", "rate_rad_s", "rate")


def register(sub) -> None:
    from ..noise_id.units import RATE_UNITS

    p = sub.add_parser("noise-id", help="identify a sensor's noise from a static log (Allan deviation, range noise)")
    p.add_argument("log", help="CSV, Parquet, ROS 2 bag folder or .mcap file")
    p.add_argument("--sensor", required=True, choices=SENSORS, help="kind of sensor the log is from")
    p.add_argument("--column", default=None,
                   help="column of the readings (gyro: default angular_velocity.z, gyro_z, wz, rate_rad_s or rate; "
                        "compass: heading_rad or heading_deg; range sensors: default range_m)")
    p.add_argument("--rate-hz", type=float, default=None, help="sample rate when the log has no time column")
    p.add_argument("--unit", default="rad/s", choices=sorted(RATE_UNITS), help="unit of a gyro column (default rad/s)")
    p.add_argument("--tau-max", type=float, default=None, help="longest averaging time (s); default a tenth of the log")
    p.add_argument("--topic", default=None, help="the sensor_msgs/Imu topic of a bag with several")
    p.add_argument("--zone", default=None, metavar="X,Y",
                   help="compass: centre (m) of a magnetic disturbance zone to fit from the x_m, y_m columns")
    p.add_argument("--wheel-radius-m", type=float, default=None, help="encoders: nominal wheel radius (m)")
    p.add_argument("--counts-per-rev", type=int, default=None, help="encoders: counts per revolution (lines x quadrature)")
    p.add_argument("--base", default=None, help="range sensors: the sensor file whose noise fields are replaced "
                                                "(default: the shipped laser_sick_lms200, sonar_polaroid or ir_phase)")
    p.add_argument("--out", required=True, help="output folder")
    add_arguments(p, plots=False)
    p.set_defaults(func=run)


def _digest(path: Path) -> str:
    h = hashlib.sha256()
    if path.is_dir():
        for f in sorted(path.rglob("*")):
            if f.is_file():
                h.update(f.name.encode())
                h.update(f.read_bytes())
    else:
        h.update(path.read_bytes())
    return h.hexdigest()


def _csv_text(header, rows) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows(rows)
    return buf.getvalue()


def _gyro(args, log) -> dict:
    import numpy as np

    from ..noise_id.allan import identify
    from ..noise_id.plots import allan_figure
    from ..noise_id.ranges import grid_step
    from ..noise_id.readers import sample_times
    from ..noise_id.spec_writer import gyro_spec
    from ..noise_id.units import RATE_UNITS, arw_deg_per_sqrt_h, rate_deg_per_h

    name = args.column or next((c for c in GYRO_COLUMNS if c in log.columns), None)
    if name is None:
        raise ConfigError(log.file, "--column", f"no gyro column found ({', '.join(GYRO_COLUMNS)}); name one with "
                                                f"--column (the log has: {', '.join(sorted(log.columns))})")
    x = log.finite_column(name) * RATE_UNITS[args.unit]
    _t, rate = sample_times(log, args.rate_hz, x.size)
    idn = identify(x, rate, "rad/s", args.tau_max, log.file, name)
    res = grid_step(x)
    spec, spec_text = gyro_spec(idn, rate, res, log.file)
    c = idn.curve
    files = {
        "allan.csv": _csv_text(["tau_s", "adev_rad_s", "lo_rad_s", "hi_rad_s", "edf"],
                               [[f"{a:.9g}" for a in row] for row in zip(c.tau_s, c.adev, c.lo, c.hi, c.edf)]),
        "gyro.yaml": spec_text,
    }
    units = {"Q": "rad", "N": "rad/sqrt(s)", "B": "rad/s", "K": "rad/s/sqrt(s)"}
    rows, terms = [], {}
    for k, t in idn.terms.items():
        if t.visible:
            region = f"{t.region_s[0]:.4g}-{t.region_s[1]:.4g}"
            rows.append([k, f"{t.value:.6g}", f"{t.lo:.6g}", f"{t.hi:.6g}", units[k], f"{t.tau_s:.4g}", region])
        else:
            rows.append([k, "", "", "", units[k], "", "not visible"])
        terms[k] = None if not t.visible else {"value": t.value, "ci68": [t.lo, t.hi], "unit": units[k],
                                               "tau_s": t.tau_s, "region_s": list(t.region_s)}
    f = idn.fit
    for k, key, v, u in (("fit N", "arw", f.arw, "rad/sqrt(s)"), ("fit GM sigma", "gm_sigma", f.gm_sigma, "rad/s"),
                         ("fit GM tau_c", "gm_tau_s", f.gm_tau_s, "s"), ("fit K", "rrw", f.rrw, "rad/s/sqrt(s)")):
        lo, hi = f.ci.get(key, (math.nan, math.nan))
        rows.append([k, f"{v:.6g}", f"{lo:.6g}", f"{hi:.6g}", u, "", "whole curve"])
    fl = idn.flicker
    for k, key, v, u in (("flicker fit N", "arw", fl.arw, "rad/sqrt(s)"),
                         ("flicker fit B", "instability", fl.instability, "rad/s"),
                         ("flicker fit tau_min", "tau_min_s", fl.tau_min_s, "s"),
                         ("flicker fit tau_max", "tau_max_s", fl.tau_max_s, "s"),
                         ("flicker fit K", "rrw", fl.rrw, "rad/s/sqrt(s)")):
        lo, hi = fl.ci.get(key, (math.nan, math.nan))
        rows.append([k, f"{v:.6g}", f"{lo:.6g}", f"{hi:.6g}", u, "", "whole curve"])
    files["terms.csv"] = _csv_text(["term", "value", "lo68", "hi68", "unit", "read_at_tau_s", "slope_region_s"], rows)
    from ..outputs import figure_png
    title = (f"{Path(log.file).name} [{name}], {rate:g} Hz, {c.duration_s / 3600:.3g} h")
    pngs = {"allan.png": figure_png(allan_figure(idn, title))}
    headline = {"N_rad_per_sqrt_s": terms["N"] and terms["N"]["value"],
                "N_deg_per_sqrt_h": terms["N"] and arw_deg_per_sqrt_h(terms["N"]["value"]),
                "B_rad_s": terms["B"] and terms["B"]["value"],
                "B_deg_per_h": terms["B"] and rate_deg_per_h(terms["B"]["value"])}
    summary = {"sensor": "gyro", "column": name, "unit_in_log": args.unit, "rate_hz": rate,
               "samples": int(x.size), "duration_s": c.duration_s, "tau_max_s": float(c.tau_s[-1]),
               "headline": headline, "terms": terms,
               "fit": {"arw_rad_per_sqrt_s": f.arw, "gm_sigma_rad_s": f.gm_sigma, "gm_tau_s": f.gm_tau_s,
                       "rrw_rad_s_per_sqrt_s": f.rrw, "ci68": f.ci, "rms_log": f.rms_log},
               "flicker_fit": {"arw_rad_per_sqrt_s": fl.arw, "bias_instability_rad_s": fl.instability,
                               "bias_instability_tau_s": [fl.tau_min_s, fl.tau_max_s],
                               "rrw_rad_s_per_sqrt_s": fl.rrw, "ci68": fl.ci, "rms_log": fl.rms_log},
               "spec_form": idn.form,
               "resolution_rad_s": res, "spec": spec}
    lines = [f"{k}: not visible" if v is None else f"{k} = {v['value']:.4g} {units[k]} (68 % CI {v['ci68'][0]:.4g}-"
             f"{v['ci68'][1]:.4g}, read at tau = {v['tau_s']:.3g} s)" for k, v in terms.items()]
    lines.append(f"fit: N = {fl.arw:.4g} rad/sqrt(s), bias instability B = {fl.instability:.4g} rad/s flat from "
                 f"{fl.tau_min_s:.4g} s to {fl.tau_max_s:.4g} s, K = {fl.rrw:.3g} rad/s/sqrt(s) "
                 f"(rms log misfit {fl.rms_log:.3g})")
    lines.append(f"fit: N = {f.arw:.4g} rad/sqrt(s), Gauss-Markov sigma = {f.gm_sigma:.4g} rad/s, "
                 f"tau_c = {f.gm_tau_s:.4g} s, K = {f.rrw:.3g} rad/s/sqrt(s) (rms log misfit {f.rms_log:.3g})")
    lines.append(f"gyro.yaml: the {'bias-instability' if idn.form == 'flicker' else 'Gauss-Markov'} form")
    return {"files": files, "pngs": pngs, "summary": summary, "lines": lines}


def _ranges(args, log) -> dict:
    import numpy as np

    from ..noise_id.plots import range_figure
    from ..noise_id.ranges import fit_ranges
    from ..noise_id.spec_writer import range_spec

    col = args.column or "range_m"
    reading = log.column(col)
    dist = log.finite_column("distance_m")
    valid = log.finite_column("valid") if "valid" in log.columns else None
    inc = log.finite_column("incidence_deg") if "incidence_deg" in log.columns else None
    fit = fit_ranges(log.file, dist, reading, valid, inc)
    spec, spec_text = range_spec(args.sensor, fit, log.file, args.base)
    rows = [[f"{r.distance_m:.6g}", r.n, f"{r.bias_m:.6g}", f"{r.sigma_m:.6g}", f"{float(fit.sigma_at(r.distance_m)):.6g}",
             f"{r.dropout:.4g}"] for r in fit.rows]
    files = {"ranges.csv": _csv_text(["distance_m", "valid_readings", "bias_m", "sigma_m", "sigma_fit_m", "dropout"], rows),
             f"{args.sensor}.yaml": spec_text}
    if fit.dropout is not None:
        files["dropout.csv"] = _csv_text(["incidence_deg", "dropout", "readings"],
                                         [[f"{a:.6g}", f"{p:.4g}", n] for a, p, n in fit.dropout])
    from ..outputs import figure_png
    pngs = {"ranges.png": figure_png(range_figure(fit, f"{Path(log.file).name} [{col}]: {args.sensor} range noise"))}
    summary = {"sensor": args.sensor, "column": col, "distances": len(fit.rows),
               "headline": {"white_m": fit.white_m, "sigma_fraction": fit.sigma_fraction,
                            "resolution_m": fit.resolution_m, "max_rel_error": fit.max_rel_error},
               "rows": [r.__dict__ for r in fit.rows], "dropout": fit.dropout, "spec": spec}
    lines = [f"white {1e3 * fit.white_m:.4g} mm, sigma_fraction {fit.sigma_fraction:.4g}, resolution "
             f"{'none' if not fit.resolution_m else f'{1e3 * fit.resolution_m:.4g} mm'} "
             f"(largest misfit {100 * fit.max_rel_error:.2g} % over {len(fit.rows)} distances)"]
    return {"files": files, "pngs": pngs, "summary": summary, "lines": lines}


def _angle_column(log, names, option):
    """(values in degrees, name) of the first column present among ``names``; *_rad converted."""
    import numpy as np

    name = next((c for c in names if c in log.columns), None)
    if name is None:
        raise ConfigError(log.file, option, f"no column {' or '.join(names)} (the log has: {', '.join(sorted(log.columns))})")
    v = log.finite_column(name)
    return (v if name.endswith("_deg") else np.degrees(v)), name


def _compass(args, log) -> dict:
    import numpy as np

    from ..noise_id.compass import fit_compass
    from ..noise_id.plots import compass_figure
    from ..noise_id.readers import sample_times
    from ..noise_id.spec_writer import compass_spec
    from ._args import numbers

    reading, name = _angle_column(log, [args.column] if args.column else ["heading_rad", "heading_deg"], "--column")
    truth, _ = _angle_column(log, ["true_heading_rad", "true_heading_deg"], "true_heading_rad")
    rate = 10.0
    if log.time_s is not None or args.rate_hz is not None:
        _t, rate = sample_times(log, args.rate_hz, reading.size)
    xy = centre = None
    if args.zone is not None:
        centre = numbers(args.zone, 2, "--zone", "X,Y (two numbers, m)")
        xy = np.column_stack([log.finite_column("x_m"), log.finite_column("y_m")])
    fit = fit_compass(log.file, reading, truth, xy, centre)
    spec, spec_text = compass_spec(fit, rate, log.file)
    rows = [[f"{h:.6g}", n, f"{m:.6g}", f"{sd:.6g}"] for h, n, m, sd in fit.headings]
    files = {"compass.csv": _csv_text(["true_heading_deg", "readings", "mean_error_deg", "std_deg"], rows),
             "compass.yaml": spec_text}
    from ..outputs import figure_png
    from ..noise_id.compass import _wrap_deg
    zd = None if xy is None else np.hypot(xy[:, 0] - centre[0], xy[:, 1] - centre[1])
    fig = compass_figure(fit, f"{Path(log.file).name} [{name}]: compass", zd, _wrap_deg(reading - truth))
    summary = {"sensor": "compass", "column": name, "headings": len(fit.headings),
               "headline": {"noise_sigma_deg": fit.noise_sigma_deg, "resolution_deg": fit.resolution_deg,
                            "bias_deg": fit.bias_deg}, "harmonics_deg": fit.harmonics_deg, "zone": fit.zone,
               "spec": spec}
    lines = [f"noise sigma {fit.noise_sigma_deg:.4g} deg, resolution "
             f"{'none' if not fit.resolution_deg else f'{fit.resolution_deg:.4g} deg'}, mean error {fit.bias_deg:.3g} deg"]
    if fit.zone:
        lines.append(f"zone: deflection {fit.zone['deflection_deg']:.4g} deg, radius {fit.zone['radius_m']:.4g} m")
    return {"files": files, "pngs": {"compass.png": figure_png(fig)}, "summary": summary, "lines": lines}


def _encoders(args, log) -> dict:
    from ..noise_id.encoders import fit_wheel
    from ..noise_id.readers import sample_times
    from ..noise_id.spec_writer import encoder_spec

    if args.wheel_radius_m is None or not (math.isfinite(args.wheel_radius_m) and args.wheel_radius_m > 0):
        raise ConfigError(CLI, "--wheel-radius-m", "required for encoders: the nominal wheel radius, a positive number of m")
    if args.counts_per_rev is None or args.counts_per_rev <= 0:
        raise ConfigError(CLI, "--counts-per-rev", "required for encoders: counts per revolution, a positive whole number")
    names = [c[len("ticks_"):] for c in log.columns if c.startswith("ticks_")]
    if not names:
        raise ConfigError(log.file, "ticks_WHEEL", f"no tick columns ticks_<wheel> (the log has: {', '.join(sorted(log.columns))})")
    n = log.column(f"ticks_{names[0]}").size
    _t, rate = sample_times(log, args.rate_hz, n)
    wheels = [fit_wheel(log.file, w, log.finite_column(f"ticks_{w}"), log.finite_column(f"true_travel_{w}_m"),
                        args.wheel_radius_m, args.counts_per_rev) for w in names]
    spec, spec_text = encoder_spec(wheels, args.counts_per_rev, rate, log.file)
    rows = [[w.name, f"{w.diameter_factor:.8g}", f"{w.resolution_m:.6g}", f"{w.slip_m_per_sqrt_m:.6g}",
             f"{w.intercept_m2:.6g}", f"{w.resolution_m ** 2 / 6:.6g}", f"{w.travel_m:.6g}"] for w in wheels]
    files = {"encoders.csv": _csv_text(["wheel", "diameter_factor", "resolution_m", "slip_m_per_sqrt_m",
                                        "fitted_q2_over_6_m2", "resolution2_over_6_m2", "travel_m"], rows),
             "encoders.yaml": spec_text}
    from ..noise_id.plots import encoder_figure
    from ..outputs import figure_png
    summary = {"sensor": "encoders", "wheels": [w.__dict__ for w in wheels], "rate_hz": rate, "spec": spec,
               "headline": {"slip_m_per_sqrt_m": [w.slip_m_per_sqrt_m for w in wheels],
                            "diameter_factor": [w.diameter_factor for w in wheels]}}
    lines = [f"{w.name}: diameter x{w.diameter_factor:.6g}, one count {1e3 * w.resolution_m:.4g} mm, slip "
             f"{1e3 * w.slip_m_per_sqrt_m:.4g} mm/sqrt(m) over {w.travel_m:.4g} m" for w in wheels]
    return {"files": files, "pngs": {"encoders.png": figure_png(encoder_figure(wheels, Path(log.file).name))},
            "summary": summary, "lines": lines}


def run(args) -> int:
    from .. import __version__
    from ..noise_id.readers import read_log
    from ..outputs import check_folder, replacing_folder

    out = check_folder(args.out)
    if args.rate_hz is not None and not (math.isfinite(args.rate_hz) and args.rate_hz > 0):
        raise ConfigError(CLI, "--rate-hz", "must be a positive number of samples per second")
    if args.tau_max is not None and not (math.isfinite(args.tau_max) and args.tau_max > 0):
        raise ConfigError(CLI, "--tau-max", "must be a positive number of seconds")
    if args.sensor != "gyro" and args.base is not None and not Path(args.base).is_file():
        raise ConfigError(CLI, "--base", f"{args.base}: no such sensor file")
    progress = Progress("noise-id", args.quiet)
    with progress.phase(f"reading and identifying {Path(args.log).name}"):   # every bad input stops in here
        log = read_log(args.log, args.topic)
        result = {"gyro": _gyro, "compass": _compass, "encoders": _encoders}.get(args.sensor, _ranges)(args, log)
        summary = {"command": "noise-id", "version": __version__, "log": str(Path(args.log).resolve()),
                   "log_sha256": _digest(Path(args.log)), "notes": log.notes, **result["summary"]}
    with progress.phase("writing"):
        with replacing_folder(out, "noise-id") as tmp:
            for name, text in result["files"].items():
                (tmp / name).write_text(text)
            for name, data in result["pngs"].items():
                (tmp / name).write_bytes(data)
            (tmp / "summary.json").write_text(json.dumps(summary, indent=2, default=_json) + "\n")
    for line in result["lines"]:
        print(line)
    progress.wrote(files_in(out))
    progress.list_files()
    return 0


def _json(v):
    import numpy as np

    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    raise TypeError(type(v).__name__)
