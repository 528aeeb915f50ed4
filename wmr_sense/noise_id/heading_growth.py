"""Heading-error growth of gyro-only integration: closed forms and a study's Monte-Carlo runs.

Integrating a rate with error e(t) gives the heading error psi(t) = int_0^t e.  Its variance, for
each noise piece of the gyro (docs/sensors.md, Gyro):

- white rate noise of angle random walk N: var psi = N^2 t (the random walk of angle);
- stationary Gauss-Markov bias (sigma, tau_c): var psi = 2 sigma^2 tau_c^2 (t/tau_c - 1 + e^(-t/tau_c)),
  N^2-like growth 2 sigma^2 tau_c t for t >> tau_c, (sigma t)^2 for t << tau_c;
- bias instability B: the sum of its Gauss-Markov components' variances (it is their sum);
- turn-on bias of std s0 (constant in a run): var psi = s0^2 t^2;
- rate random walk K: var psi = K^2 t^3 / 3.

The pieces are independent, so the variances add.  :func:`study_heading_errors` runs the trials
of a study (``studies/gyro_heading_growth.yaml``) through the library and returns each trial's
heading error (estimate - truth) over time, for :func:`growth_figure` to draw the analytic
sigma_psi(t) over the Monte-Carlo band.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def var_white(t, arw):
    return arw ** 2 * np.asarray(t, dtype=float)


def var_gauss_markov(t, sigma, tau_c):
    r = np.asarray(t, dtype=float) / tau_c
    return 2.0 * sigma ** 2 * tau_c ** 2 * (r - 1.0 + np.exp(-r))


def var_turn_on(t, sigma0):
    return (sigma0 * np.asarray(t, dtype=float)) ** 2


def var_random_walk(t, rrw):
    return rrw ** 2 * np.asarray(t, dtype=float) ** 3 / 3.0


def heading_variance(t, spec) -> np.ndarray:
    """Closed-form var psi(t) of a gyro spec (``GyroSpec``) at rest or on a known path."""
    from ..sensors.noise import flicker_components

    var = (var_white(t, spec.arw_rad_per_sqrt_s) + var_gauss_markov(t, spec.gauss_markov_sigma_rad_s, spec.gauss_markov_tau_s)
           + var_turn_on(t, spec.turn_on_bias_sigma_rad_s) + var_random_walk(t, spec.rrw_rad_s_per_sqrt_s))
    if spec.bias_instability_rad_s > 0:
        for s, tc in zip(*flicker_components(spec.bias_instability_rad_s, *spec.bias_instability_tau_s)):
            var = var + var_gauss_markov(t, s, tc)
    return var


@dataclass
class PointRuns:
    label: str
    spec: object                 # the trials' GyroSpec
    time_s: np.ndarray
    errors: np.ndarray           # (trials, time) heading error, rad

    def mc_sigma(self) -> np.ndarray:
        """Spread of the heading error across trials (about the trials' mean: the path's own
        integration error is the same in every trial)."""
        return np.std(self.errors, axis=0, ddof=1)

    def mc_band(self, ci: float = 0.95) -> tuple[np.ndarray, np.ndarray]:
        """Chi-squared interval of the spread with n - 1 degrees of freedom."""
        from scipy.stats import chi2

        n = self.errors.shape[0]
        s = self.mc_sigma()
        lo = s * math.sqrt((n - 1) / chi2.ppf(0.5 + ci / 2, n - 1))
        hi = s * math.sqrt((n - 1) / chi2.ppf(0.5 - ci / 2, n - 1))
        return lo, hi


def study_heading_errors(study_file: str, gyro: str = "gyro", scale: int = 1) -> list[PointRuns]:
    """Every point of the study: its trials run through the library, heading error over time."""
    from ..geometry import wrap_angle
    from ..sim.loop import run_loop
    from ..sim.scenario import load_scenario
    from ..studies.plan import study_trials, trial_overrides
    from ..studies.spec import load_study

    study = load_study(study_file)
    by_point: dict[int, list] = {}
    for trial in study_trials(study, scale):
        sc = load_scenario(study.scenario_path, trial_overrides(study, trial))
        s = run_loop(sc).log.signals()
        err = wrap_angle(np.asarray(s["est_phi"]) - np.asarray(s["true_phi"]))
        by_point.setdefault(trial.point.index, []).append((trial.point, sc.sensors[gyro].spec, np.asarray(s["time_s"]), err))
    out = []
    for _, runs in sorted(by_point.items()):
        point, spec, t, _ = runs[0]
        axes = {a.path: a for a in study.axes}
        label = ", ".join(f"{k.split('.')[-1]}: {axes[k].label(v)}" for k, v in point.params.items())
        out.append(PointRuns(label, spec, t - t[0], np.array([r[3] for r in runs])))
    return out


def growth_figure(points: list[PointRuns], title: str):
    """sigma_psi(t): the Monte-Carlo spread with its 95 % band and the closed form, one panel a point."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(points)
    cols = min(3, n)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.4 * rows), dpi=100, squeeze=False)
    for ax, p in zip(axes.ravel(), points):
        t = p.time_s
        lo, hi = p.mc_band()
        ax.fill_between(t, np.degrees(lo), np.degrees(hi), color="C0", alpha=0.3, lw=0,
                        label=f"Monte-Carlo sigma, 95 % band ({p.errors.shape[0]} runs)")
        ax.plot(t, np.degrees(p.mc_sigma()), color="C0", lw=1)
        s = p.spec
        ax.plot(t, np.degrees(np.sqrt(heading_variance(t, s))), "k--", lw=1.5, label="closed form")
        ax.plot(t, np.degrees(np.sqrt(var_white(t, s.arw_rad_per_sqrt_s))), ":", color="C1", label="N sqrt(t)")
        ax.set_title(p.label, fontsize=8)
        ax.set_xlabel("time t (s)")
        ax.set_ylabel("heading error sigma_psi (deg)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6.5, loc="upper left")
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


__all__ = ["var_white", "var_gauss_markov", "var_turn_on", "var_random_walk", "heading_variance",
           "PointRuns", "study_heading_errors", "growth_figure"]
