"""Human labels with units for what the figures show: robot inputs, summary metrics and the
parameters a study sweeps.  One registry, so a quantity reads the same in every figure and in
the HTML report.  Pure Python (no matplotlib): the study report's tables use it too.

A label is math text where a symbol exists (``$\\omega$ (rad/s)``); ``plain`` gives the same
without the dollar signs' markup for HTML and Markdown.
"""
from __future__ import annotations

import re

#: Robot inputs by the robots' ``input_names``: (symbol, unit).
INPUTS = {
    "v": (r"$v$", "m/s"), "omega": (r"$\omega$", "rad/s"), "v1": (r"$v_1$", "m/s"),
    "psi_dot": (r"$\dot\psi$", "rad/s"), "vx": (r"$v_x$", "m/s"), "vy": (r"$v_y$", "m/s"),
    "theta_w_dot": (r"$\dot\theta_w$", "rad/s"), "volt_r": (r"$V_r$", "V"), "volt_l": (r"$V_l$", "V"),
    "tau_r": (r"$\tau_r$", "N m"), "tau_l": (r"$\tau_l$", "N m"), "tau1": (r"$\tau_1$", "N m"),
    "tau2": (r"$\tau_2$", "N m"), "tau3": (r"$\tau_3$", "N m"),
}

#: Summary metrics: (label, unit or "" for a pure number).
METRICS = {
    "tracking_rms_m": ("RMS tracking error", "m"),
    "tracking_final_m": ("final tracking error", "m"),
    "tracking_max_m": ("largest tracking error", "m"),
    "tracking_heading_rms_rad": ("RMS heading tracking error", "rad"),
    "position_rmse_m": ("position RMSE of the estimate", "m"),
    "heading_rmse_rad": ("heading RMSE of the estimate", "rad"),
    "position_error_final_m": ("final position error of the estimate", "m"),
    "position_error_max_m": ("largest position error of the estimate", "m"),
    "path_length_m": ("path length", "m"),
    "nees_mean": ("mean NEES", ""),
    "nees_share_in_band": ("share of time NEES in its 95 % band", ""),
    "inside_2sigma_share": (r"share of time inside the 2$\sigma$ ellipse", ""),
    "consistent": ("consistent run (1 = yes)", ""),
    "gate_rejections": ("measurements rejected by the gate", ""),
    "wall_time_s": ("computer time per run", "s"),
    "completed": ("run completed (1 = yes)", ""),
}

#: Symbols of common parameter names (the last part of a dotted path).
SYMBOLS = {"K_x": r"$K_x$", "K_y": r"$K_y$", "K_phi": r"$K_\phi$", "K_1": r"$K_1$", "K_2": r"$K_2$",
           "K_3": r"$K_3$", "k_1": r"$k_1$", "k_2": r"$k_2$", "k_3": r"$k_3$", "zeta": r"$\zeta$",
           "a": r"$a$", "b": r"$b$", "gamma": r"$\gamma$", "lambda": r"$\lambda$"}

#: Unit suffixes of the project's parameter names (longest first).
SUFFIXES = [("_rad_s2", "rad/s$^2$"), ("_m_s2", "m/s$^2$"), ("_rad_s", "rad/s"), ("_deg_s", "deg/s"),
            ("_m_s", "m/s"), ("_hz", "Hz"), ("_deg", "deg"), ("_rad", "rad"), ("_mm", "mm"), ("_m", "m"),
            ("_s", "s"), ("_pct", "%"), ("_ppm", "ppm")]


def with_unit(label: str, unit: str) -> str:
    return f"{label} ({unit})" if unit else label


def input_label(name: str) -> str:
    """``"$\\omega$ (rad/s)"`` for a robot input name; unknown names are shown as given."""
    sym, unit = INPUTS.get(name, (name, ""))
    return with_unit(sym, unit)


def _sensor_counts(parts: list[str]) -> str | None:
    if len(parts) == 3 and parts[0] == "sensors":
        what = {"readings": "readings", "valid": "valid readings", "updates": "updates",
                "rejected": "rejected updates"}.get(parts[2])
        if what:
            return f"{parts[1]}: {what}"
    if len(parts) == 2 and parts[0] == "events":
        return f"'{parts[1]}' events"
    return None


def metric_label(metric: str) -> str:
    """``"RMS tracking error (m)"`` for ``tracking_rms_m``; unknown metrics get their unit from
    the name's suffix and their words from the rest."""
    if metric in METRICS:
        return with_unit(*METRICS[metric])
    counted = _sensor_counts(metric.split("."))
    if counted:
        return counted
    return _from_name(metric)


def axis_label(path: str) -> str:
    """A swept parameter: ``controller.K_x`` -> ``"controller gain $K_x$"``,
    ``sensors.sonar.noise.sigma_m`` -> ``"sonar noise sigma (m)"``."""
    parts = path.split(".")
    last = parts[-1]
    context = [p for p in parts[:-1] if p not in ("sensors", "spec", "params", "noise_model")]
    if last in SYMBOLS:
        head = " ".join(context)
        return f"{head} {'gain ' if head == 'controller' else ''}{SYMBOLS[last]}".strip()
    return " ".join([*context, _from_name(last)]).strip()


def _from_name(name: str) -> str:
    for suffix, unit in SUFFIXES:
        if name.endswith(suffix) and len(name) > len(suffix):
            return with_unit(name[: -len(suffix)].replace("_", " "), unit)
    return name.replace("_", " ")


def plain(label: str) -> str:
    """A label without math-text markup (for HTML and Markdown)."""
    text = label.replace("$^2$", "²")
    text = re.sub(r"\\(omega|phi|psi|tau|theta|sigma|zeta|gamma|lambda)",
                  lambda m: {"omega": "ω", "phi": "φ", "psi": "ψ", "tau": "τ", "theta": "θ", "sigma": "σ",
                             "zeta": "ζ", "gamma": "γ", "lambda": "λ"}[m.group(1)], text)
    text = re.sub(r"\\dot", "d", text)
    text = re.sub(r"\\tilde", "~", text)
    return text.replace("$", "").replace("{", "").replace("}", "")


def unit_of_metric(metric: str) -> str:
    if metric in METRICS:
        return METRICS[metric][1]
    for suffix, unit in SUFFIXES:
        if metric.endswith(suffix):
            return unit
    return ""


__all__ = ["INPUTS", "METRICS", "axis_label", "input_label", "metric_label", "plain", "unit_of_metric"]
