#!/usr/bin/env python
"""Redraw the figures of the "Vision-based control" section of docs/controllers.md: one per
law, from a run of its shipped scenario (the robot path and the image-feature trajectories).

    python docs/make_vision_figures.py [line_following omni_servo omni_line wall_following landmark_fov
                                        leader_static pan_camera ceiling_camera]
                                                  # writes docs/img/vision_*.png
"""
from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from wmr_sense.sim.loop import run_loop  # noqa: E402
from wmr_sense.sim.scenario import load_scenario  # noqa: E402
from wmr_sense.vision.features import square_target  # noqa: E402

IMG = ROOT / "docs" / "img"


def run(name: str):
    sc = load_scenario(ROOT / "scenarios" / f"{name}.yaml")
    r = run_loop(sc)
    frames = [m for m in r.log.measurements if m.valid]
    t = np.array([m.time_s for m in frames])
    f = np.array([np.asarray(m.value, dtype=float).ravel() for m in frames])
    return sc, r.log.signals(), t, f


def path_panel(ax, s, title: str) -> None:
    ax.plot(s["true_x"], s["true_y"], label="robot path (truth)")
    ax.plot(s["true_x"][0], s["true_y"][0], "o", label="start")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(title)
    ax.grid(alpha=0.3)


def line_following() -> None:
    sc, s, t, f = run("vision_line_following")
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
    path_panel(ax[0], s, "9.7: downward camera, path")
    ax[0].plot([-6, 6], [0, 0], color="navy", lw=3, alpha=0.3, label="painted line")
    ax[0].set_xlim(-5.5, 1.5)
    ax[0].legend(loc="upper right")
    ax[1].plot(t, f[:, 0], label="rho (mu x distance, l_f = 1)")
    ax[1].plot(t, f[:, 1], label="theta (rad)")
    ax[1].axhline(0.0, color="k", lw=0.8, ls="--", label="goal (0)")
    ax[1].set_xlabel("time (s)")
    ax[1].set_ylabel("image feature")
    ax[1].set_title("line features from the rendered images")
    ax[1].legend()
    ax[1].grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(IMG / "vision_line_following.png", dpi=110)


def omni_servo() -> None:
    sc, s, t, f = run("vision_omni_servo")
    fd = square_target(sc.controller.spec.eta_px)
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
    path_panel(ax[0], s, "9.9.3: omni visual servoing, path")
    ax[0].plot([-3.06, -2.94], [4.0, 4.0], "s", color="crimson", label="target marks (seen from above)")
    ax[0].plot(-3.0, 3.28, "x", color="k", label="pose where the square has half side eta")
    ax[0].legend(loc="upper left", fontsize=8)
    names = ["red", "green", "yellow", "magenta"]
    for i, c in enumerate(["crimson", "green", "goldenrod", "m"]):
        ax[1].plot(f[:, i], f[:, 4 + i], ".", ms=2, color=c, label=f"{names[i]} corner")
        ax[1].plot(fd[i], fd[4 + i], "x", ms=12, mew=2.5, color="k", zorder=5)
    ax[1].set_xlim(-48, 48)
    ax[1].set_ylim(36, -36)
    ax[1].set_xlabel("x_im (px, right)")
    ax[1].set_ylabel("y_im (px, down)")
    ax[1].set_title("corners in the virtual view (x: desired)")
    ax[1].legend(fontsize=8)
    ax[1].grid(alpha=0.3)
    err = np.abs(f - fd)
    ax[2].plot(t, err.mean(axis=1), label="mean |e| over the 8 coordinates")
    ax[2].plot(t, err.max(axis=1), alpha=0.5, label="max |e|")
    ax[2].axhline(2.0, color="k", ls="--", lw=0.8, label="2 px (book N10)")
    ax[2].set_xlabel("time (s)")
    ax[2].set_ylabel("feature error (px)")
    ax[2].set_yscale("log")
    ax[2].set_title("feature error, 33 ms frames, 2 px^2 noise")
    ax[2].legend(fontsize=8)
    ax[2].grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(IMG / "vision_omni_servo.png", dpi=110)


def omni_line() -> None:
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
    for mirror, style in (("hyperbolic", "-"), ("parabolic", "--")):
        sc, s, t, f = run(f"vision_omni_line_{mirror}")
        ax[0].plot(s["true_x"], s["true_y"], style, label=f"path, {mirror} mirror")
        ax[1].plot(t, f[:, 2], style, label=f"y_c (m), {mirror}")
        ax[1].plot(t, f[:, 3], style, label=f"phi (rad), {mirror}")
    ax[0].plot([-6, 6], [0, 0], color="navy", lw=3, alpha=0.3, label="painted line")
    ax[0].axhline(0.5, color="k", ls=":", lw=0.8, label="y_c,d = 0.5 m")
    ax[0].set_xlabel("x (m)")
    ax[0].set_ylabel("y (m)")
    ax[0].set_xlim(-5.5, 3.5)
    ax[0].set_title("13.7.3: omni line following, path")
    ax[0].legend(fontsize=8)
    ax[0].grid(alpha=0.3)
    ax[1].axhline(0.5, color="k", ls=":", lw=0.8, label="y_c,d")
    ax[1].set_xlabel("time (s)")
    ax[1].set_ylabel("feature from the line conic (h3, h4)")
    ax[1].set_title("y_c = h / sqrt(h3^2 + h4^2) and the heading")
    ax[1].legend(fontsize=8)
    ax[1].grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(IMG / "vision_omni_line.png", dpi=110)


def wall_following() -> None:
    sc, s, t, f = run("vision_omni_wall_following")
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
    path_panel(ax[0], s, "9.5.2: omni wall following, path")
    ax[0].axhline(0.0, color="0.3", lw=4, label="south wall (y = 0)")
    ax[0].axhline(1.0, color="k", ls=":", lw=0.8, label="d_0 = 1.0 m")
    ax[0].set_ylim(-0.3, 1.8)
    ax[0].legend(fontsize=8, loc="upper right")
    ax[1].plot(t, f[:, 0], label="d from the floor edge (m)")
    ax[1].plot(t, f[:, 1], label="beta, heading to the wall (rad)")
    ax[1].plot(s["time_s"], s["true_y"], "--", alpha=0.7, label="true distance (m)")
    ax[1].axhline(1.0, color="k", ls=":", lw=0.8, label="d_0")
    ax[1].set_xlabel("time (s)")
    ax[1].set_ylabel("image feature")
    ax[1].set_title("wall features from a Sobel gradient of the omni image")
    ax[1].legend(fontsize=8)
    ax[1].grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(IMG / "vision_omni_wall_following.png", dpi=110)


def landmark_fov() -> None:
    sc, s, t, f = run("vision_landmark_fov")
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    path_panel(ax[0], s, "9.6: landmark kept in view, path")
    a = np.linspace(0, 2 * np.pi, 200)
    for r, lab in ((1.0, "annulus rho_min = 1 m"), (3.0, "rho_max = 3 m")):
        ax[0].plot(2.5 + r * np.cos(a), 2.5 + r * np.sin(a), ":", color="0.5", lw=0.8, label=lab)
    ax[0].plot(2.5, 2.5, "*", ms=14, color="darkorange", mec="k", label="landmark")
    ax[0].plot(1.3, 2.5, "x", color="k", ms=9, label="goal (rho_d = 1.2 m, theta_d = pi)")
    ax[0].legend(fontsize=7, loc="upper left")
    ax[1].plot(t, np.degrees(np.arctan(f[:, 0])), ".", ms=2, label="landmark bearing psi in the image (deg)")
    ax[1].axhline(30.0, color="r", ls="--", lw=0.8, label="image edges +-30 deg (N5)")
    ax[1].axhline(-30.0, color="r", ls="--", lw=0.8)
    x, y = s["true_x"] - 2.5, s["true_y"] - 2.5
    ax[1].plot(s["time_s"], np.degrees(np.unwrap(np.arctan2(y, x))) / 10.0, label="theta / 10 (deg)")
    ax[1].plot(s["time_s"], 10.0 * np.hypot(x, y), label="10 x rho (m)")
    ax[1].set_xlabel("time (s)")
    ax[1].set_ylabel("deg, or as labelled")
    ax[1].set_title("bearing from the image; polar state")
    ax[1].legend(fontsize=7)
    ax[1].grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(IMG / "vision_landmark_fov.png", dpi=110)


def leader_static() -> None:
    sc, s, t, f = run("vision_leader_static")
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
    path_panel(ax[0], s, "9.5.3: follower behind a standing leader, path")
    ax[0].plot([-3.15, -2.85], [-4.0, -4.0], "s", color="crimson", label="leader's pattern (seen from above)")
    a = np.linspace(0, np.pi, 100)
    ax[0].plot(-3.0 + 0.5 * np.cos(a), -4.0 + 0.5 * np.sin(a), ":", color="k", lw=0.8, label="l_d = 0.5 m")
    ax[0].legend(fontsize=8, loc="upper left")
    ax[1].plot(t, f[:, 0], label="l (m)")
    ax[1].plot(t, f[:, 1], label="varphi, bearing (rad)")
    ax[1].plot(t, f[:, 2], label="phi, relative orientation (rad)")
    ax[1].axhline(0.5, color="k", ls=":", lw=0.8, label="l_d")
    ax[1].set_xlabel("time (s)")
    ax[1].set_ylabel("pattern feature")
    ax[1].set_title(f"four-mark pattern (9.59-9.61); final v0_hat = {sc.controller.v0_hat:.3f} m/s")
    ax[1].legend(fontsize=8)
    ax[1].grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(IMG / "vision_leader_static.png", dpi=110)


def pan_camera() -> None:
    sc, s, t, f = run("vision_pan_camera")
    ctl = sc.controller
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
    path_panel(ax[0], s, "9.5.1 / Ex. 9.1: pan camera, path to x_d = 0")
    marks = np.array([ctl.spec.target_distance_m, 0.0]) + ctl.marks
    ax[0].plot(marks[:, 0], marks[:, 1], "s", color="crimson", label="target points D, E, F")
    ax[0].plot(0.0, 0.0, "x", color="k", ms=9, label="goal x_d = 0")
    k = np.arange(0, len(s["time_s"]), 40)
    ang = s["true_phi"][k] + s["true_psi"][k]
    ax[0].quiver(s["true_x"][k], s["true_y"][k], np.cos(ang), np.sin(ang), width=0.004, scale=14,
                 color="0.4", label="camera axis (phi + psi)")
    ax[0].legend(fontsize=7, loc="upper right")
    for i, name in enumerate("DEF"):
        ax[1].plot(t, np.degrees(np.arctan(f[:, i])), ".", ms=2, label=f"bearing of {name} in the image (deg)")
    ax[1].axhline(30.0, color="r", ls="--", lw=0.8, label="image edges +-30 deg")
    ax[1].axhline(-30.0, color="r", ls="--", lw=0.8)
    ax[1].plot(s["time_s"], 100.0 * np.hypot(s["true_x"], s["true_y"]), label="distance to x_d (cm)")
    ax[1].plot(s["time_s"], np.degrees(s["true_psi"]), label="pan angle psi (deg)")
    ax[1].set_xlabel("time (s)")
    ax[1].set_ylabel("deg, or as labelled")
    ax[1].set_title("features f = y / x (9.17) from the rendered images")
    ax[1].legend(fontsize=7)
    ax[1].grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(IMG / "vision_pan_camera.png", dpi=110)


def ceiling_camera() -> None:
    runs = {}
    for robust in ("sat", "sgn"):
        sc = load_scenario(ROOT / "scenarios" / "vision_ceiling_camera.yaml", {"controller.robust": robust})
        runs[robust] = (sc, run_loop(sc).log.signals())
    sc, s = runs["sat"]
    fig, ax = plt.subplots(1, 3, figsize=(14, 3.8))
    path_panel(ax[0], s, "Ex. 9.7: ceiling camera, path")
    ax[0].plot(s["ref_x"], s["ref_y"], "--", label="desired (v_d = 1 m/s, omega_d = 0.5 rad/s)")
    ax[0].legend(fontsize=7, loc="lower right")
    for robust, (c, si) in runs.items():
        e = np.hypot(si["true_x"] - si["ref_x"], si["true_y"] - si["ref_y"])
        ax[1].semilogy(si["time_s"], np.maximum(e, 1e-6), label=f"position error (m), {robust}")
    ax[1].set_xlabel("time (s)")
    ax[1].set_ylabel("m")
    ax[1].set_title(f"errors; final lambda^ = {sc.controller.lambda_hat:.3f}, "
                    f"beta^ = ({sc.controller.beta_hat[0]:.2f}, {sc.controller.beta_hat[1]:.2f})")
    ax[1].legend(fontsize=7)
    ax[1].grid(alpha=0.3)
    for robust, (c, si) in runs.items():
        k = (si["time_s"] > 3.0) & (si["time_s"] < 4.0)
        ax[2].plot(si["time_s"][k], si["u_tau_r"][k], lw=0.7, label=f"tau_r (N m), {robust}")
    ax[2].set_xlabel("time (s)")
    ax[2].set_ylabel("N m")
    ax[2].set_title("right-wheel torque: sgn against the boundary layer")
    ax[2].legend(fontsize=7)
    ax[2].grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(IMG / "vision_ceiling_camera.png", dpi=110)


if __name__ == "__main__":
    names = sys.argv[1:] or ["line_following", "omni_servo", "omni_line", "wall_following", "landmark_fov",
                             "leader_static", "pan_camera", "ceiling_camera"]
    for name in names:
        globals()[name]()
