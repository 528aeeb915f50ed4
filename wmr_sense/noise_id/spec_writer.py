"""Sensor files that reproduce an identified log, checked by the project's own sensor loader.

Gyro: ``type: gyro`` with the pieces of the fitted form with the smaller misfit - white
(``arw_rad_per_sqrt_s``), bias instability (``bias_instability_rad_s`` flat over
``bias_instability_tau_s``) and rate random walk (``rrw_rad_s_per_sqrt_s``), the datasheet's form;
or white, Gauss-Markov (``gauss_markov_sigma_rad_s``, ``gauss_markov_tau_s``) and random walk -
and the rate resolution where the samples lie on a grid.  Range sensors: a base
sensor file (the shipped preset of the kind, or the user's) with ``sigma_fraction`` and
``noise: [white, quantization]`` replaced by the fitted pieces.
"""
from __future__ import annotations

import math
from pathlib import Path

import yaml

from ..config import load_yaml, resolve_shipped
from ..sensors.loader import sensor_from_dict

#: The sensor file a range spec starts from, per --sensor kind (noise fields replaced).
RANGE_BASES = {"laser": "laser_sick_lms200.yaml", "sonar": "sonar_polaroid.yaml", "ir": "ir_phase.yaml"}
#: Fields of a base that carry its own range noise, zeroed so the fitted pieces are all of it.
OWN_NOISE = {"ir_phase": {"phase_sigma_rad": 0.0}}


def _dump(header: list[str], data: dict) -> str:
    lines = "".join(f"# {h}\n" for h in header)
    return lines + yaml.safe_dump(data, sort_keys=False, default_flow_style=None)


def _g(v: float, digits: int = 4) -> float:
    return float(f"{v:.{digits}g}")


def gyro_spec(idn, rate_hz: float, resolution: float | None, source: str) -> tuple[dict, str]:
    """(spec dict, YAML text) of a gyro file reproducing ``idn``; loaded once as a check."""
    t = idn.terms
    data = {"type": "gyro", "description": f"identified from {Path(source).name}", "rate_hz": float(rate_hz)}
    header = [f"Gyro identified from {Path(source).name} by wmr-sense noise-id (overlapping Allan deviation)."]
    fl, gm = idn.flicker, idn.fit
    flicker_line = (f"Fit of white + bias instability + random walk: N = {fl.arw:.4g} rad/sqrt(s), B = "
                    f"{fl.instability:.4g} rad/s flat from {fl.tau_min_s:.4g} s to {fl.tau_max_s:.4g} s, "
                    f"K = {fl.rrw:.3g} rad/s/sqrt(s) (rms log misfit {fl.rms_log:.3g}).")
    gm_line = (f"Fit of white + Gauss-Markov + random walk: N = {gm.arw:.4g} rad/sqrt(s), GM sigma = "
               f"{gm.gm_sigma:.4g} rad/s, tau_c = {gm.gm_tau_s:.4g} s, K = {gm.rrw:.3g} rad/s/sqrt(s) "
               f"(rms log misfit {gm.rms_log:.3g}).")
    if idn.form == "flicker":
        data["arw_rad_per_sqrt_s"] = _g(fl.arw)
        data["bias_instability_rad_s"] = _g(fl.instability)
        data["bias_instability_tau_s"] = [_g(fl.tau_min_s), _g(fl.tau_max_s)]
        k = fl.rrw
        header += [flicker_line + "  <- this file", gm_line]
    else:
        data["arw_rad_per_sqrt_s"] = _g(gm.arw)
        data["gauss_markov_sigma_rad_s"] = _g(gm.gm_sigma)
        data["gauss_markov_tau_s"] = _g(gm.gm_tau_s)
        k = gm.rrw
        header += [gm_line + "  <- this file", flicker_line]
    if k > 0:
        data["rrw_rad_s_per_sqrt_s"] = _g(k)
    if resolution:
        data["resolution_rad_s"] = float(f"{resolution:.6g}")
    for key in ("N", "B", "K", "Q"):
        if t[key].visible:
            header.append(f"Read off the curve: {key} = {t[key].value:.4g} {t[key].unit} "
                          f"(68 % CI {t[key].lo:.4g} - {t[key].hi:.4g})")
    header.append("A static log cannot show a turn-on bias, scale factor or range: add them from the datasheet.")
    sensor_from_dict("identified", data, "<identified gyro>", "")
    return data, _dump(header, data)


def range_spec(kind: str, fit, source: str, base: str | None = None) -> tuple[dict, str]:
    """(spec dict, YAML text): the base file with the fitted range pieces; loaded once as a check."""
    path = Path(base) if base else resolve_shipped(RANGE_BASES[kind], "sensors")
    data = dict(load_yaml(path))
    data.update(OWN_NOISE.get(str(data.get("type")), {}))
    data["description"] = f"{data.get('description', kind)}; noise identified from {Path(source).name}"
    data["sigma_fraction"] = float(f"{fit.sigma_fraction:.4g}")
    noise = []
    if fit.white_m > 0:
        noise.append({"type": "white", "sigma": float(f"{fit.white_m:.4g}")})
    if fit.resolution_m:
        noise.append({"type": "quantization", "resolution": float(f"{fit.resolution_m:.6g}")})
    data["noise"] = noise
    header = [f"{kind} identified from {Path(source).name} by wmr-sense noise-id, on {path.name}:",
              f"sigma(d)^2 = {fit.white_m:.4g}^2 + ({fit.sigma_fraction:.4g} d)^2 + res^2/12 (m), res = "
              f"{f'{fit.resolution_m:.6g}' if fit.resolution_m else 'none'}; largest misfit {100 * fit.max_rel_error:.2g} %."]
    sensor_from_dict("identified", data, str(path), "")
    return data, _dump(header, data)


def compass_spec(fit, rate_hz: float, source: str) -> tuple[dict, str]:
    """(spec dict, YAML text) of a compass file with the fitted noise and resolution."""
    data = {"type": "compass", "description": f"identified from {Path(source).name}", "rate_hz": float(rate_hz),
            "noise_sigma_deg": float(f"{fit.noise_sigma_deg:.4g}")}
    if fit.resolution_deg:
        data["resolution_deg"] = float(f"{fit.resolution_deg:.6g}")
    header = [f"Compass identified from {Path(source).name} by wmr-sense noise-id.",
              f"Mean error {fit.bias_deg:.3g} deg (declination or a fixed offset: set declination_correction_deg)."]
    c = fit.harmonics_deg
    if c:
        header.append(f"Error against heading: 1st harmonic {math.hypot(c['cos1'], c['sin1']):.3g} deg (hard iron), "
                      f"2nd {math.hypot(c['cos2'], c['sin2']):.3g} deg (soft iron).")
    if fit.zone:
        z = fit.zone
        header.append(f"Disturbance zone at {z['centre']}: deflection {z['deflection_deg']:.3g} deg, radius "
                      f"{z['radius_m']:.3g} m (a world's magnetic_disturbances entry, not a sensor field).")
    sensor_from_dict("identified", data, "<identified compass>", "")
    return data, _dump(header, data)


def encoder_spec(wheels, cpr: int, rate_hz: float, source: str) -> tuple[dict, str]:
    """(spec dict, YAML text) of a wheel-encoder file: the counts per turn, each wheel's diameter
    factor and the slip density (the mean over the wheels)."""
    quad = 4 if cpr % 4 == 0 else 1
    slip = sum(w.slip_m_per_sqrt_m for w in wheels) / len(wheels)
    data = {"type": "wheel_encoders", "description": f"identified from {Path(source).name}", "rate_hz": float(rate_hz),
            "lines_per_rev": cpr // quad, "quadrature": quad,
            "diameter_errors": [float(f"{w.diameter_factor:.7g}") for w in wheels],
            "slip_sigma_m_per_sqrt_m": float(f"{slip:.4g}")}
    header = [f"Wheel encoders identified from {Path(source).name} by wmr-sense noise-id, wheels in the log's order "
              f"({', '.join(w.name for w in wheels)}): order them as the robot model's wheel_names.",
              "Per wheel: " + "; ".join(f"{w.name} diameter {w.diameter_factor:.6g}, slip {1e3 * w.slip_m_per_sqrt_m:.3g} "
                                        f"mm/sqrt(m) over {w.travel_m:.3g} m" for w in wheels)]
    sensor_from_dict("identified", data, "<identified encoders>", "")
    return data, _dump(header, data)


__all__ = ["gyro_spec", "range_spec", "compass_spec", "encoder_spec", "RANGE_BASES"]
