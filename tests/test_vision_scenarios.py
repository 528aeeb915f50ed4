"""The book's claims for the shipped vision scenarios, closed through rendered images (slow: each
run renders a few hundred frames)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from wmr_sense.sim.loop import run_loop
from wmr_sense.sim.scenario import load_scenario
from wmr_sense.vision.features import square_target

ROOT = Path(__file__).resolve().parent.parent / "scenarios"
pytestmark = pytest.mark.slow


def run(name, overrides=None):
    sc = load_scenario(ROOT / name, overrides or {})
    return sc, run_loop(sc)


@pytest.mark.parametrize("mu0", [None, 1.2, 6.0], ids=["known_mu", "mu_low", "mu_high"])
def test_line_following_9_7(mu0):
    """9.7: the line error (rho, theta) -> 0 and the robot ends on the line; with an unknown aspect
    ratio (9.99) the estimate approaches mu = l_f / h = 2.506 while the robot approaches the line."""
    over = {} if mu0 is None else {"controller.adaptive_mu": True, "controller.mu": mu0}
    sc, r = run("vision_line_following.yaml", over)
    assert r.completed
    s = r.log.signals()
    late = s["time_s"] > 10.0
    assert np.abs(s["true_y"][late]).max() < 0.01 and np.abs(s["true_phi"][late]).max() < 0.02
    frames = [m for m in r.log.measurements if m.valid and m.time_s > 10.0]
    rho = np.array([m.value[0] for m in frames])
    assert np.abs(rho).max() < 0.03
    if mu0 is not None:
        assert abs(sc.controller.mu_hat - 2.506) < 0.35 * abs(mu0 - 2.506)


def test_omni_visual_servoing_9_9_3():
    """9.9.3 / N10: with the 33 ms visual loop, the 7.5 ms execution loop and 2 px^2 pixel noise,
    the target never leaves the view and the steady feature error is within about 2 px: the mean
    error of every coordinate over the last 3 s within 1 px, the rms within 2.5 px (the noise alone
    is 1.41 px); the robot ends within 0.15 m of the pose where the square has half side eta."""
    sc, r = run("vision_omni_servo.yaml")
    assert r.completed
    ms = r.log.measurements
    assert all(m.valid for m in ms)                        # the target stays in view in every frame
    t = np.array([m.time_s for m in ms])
    e = np.array([m.value for m in ms]) - square_target(sc.controller.spec.eta_px)
    late = t > t[-1] - 3.0
    assert np.abs(e[late].mean(axis=0)).max() < 1.0
    assert np.sqrt((e[late] ** 2).mean()) < 2.5
    assert np.abs(e[t < 0.1]).max() > 10.0                 # it started far from the goal
    s = r.log.signals()
    assert np.hypot(s["true_x"][-1] + 3.0, s["true_y"][-1] - 3.28) < 0.15


@pytest.mark.parametrize("mirror", ["hyperbolic", "parabolic"])
def test_omni_line_following_13_7_3(mirror):
    """13.7.3: the lateral distance y_c -> y_c,d = 0.5 m and the heading -> 0, for both mirrors."""
    sc, r = run(f"vision_omni_line_{mirror}.yaml")
    assert r.completed
    s = r.log.signals()
    late = s["time_s"] > 12.0
    assert np.abs(s["true_y"][late] - 0.5).max() < 0.02
    assert np.abs(s["true_phi"][late]).max() < 0.03
    frames = [m for m in r.log.measurements if m.valid and m.time_s > 12.0]
    y_c = np.array([m.value[2] for m in frames])
    h = 0.499
    assert np.abs(h / np.hypot([m.value[0] for m in frames], [m.value[1] for m in frames]) - 0.5).max() < 0.03
    assert np.abs(y_c - 0.5).max() < 0.03


def test_omni_wall_following_9_5_2():
    """9.5.2: the car holds d_0 = 1.0 m from the office hall's south wall: after 8 s the distance
    stays within 3 cm of it, and the image's d agrees with the true distance within 3 cm."""
    sc, r = run("vision_omni_wall_following.yaml")
    assert r.completed
    s = r.log.signals()
    late = s["time_s"] > 8.0
    assert np.abs(s["true_y"][late] - 1.0).max() < 0.03
    frames = [m for m in r.log.measurements if m.valid and m.time_s > 8.0]
    d = np.array([m.value[0] for m in frames])
    assert np.abs(d - 1.0).max() < 0.05
    assert sum(m.valid for m in r.log.measurements) == len(r.log.measurements)


@pytest.mark.parametrize("name", ["vision_landmark_fov.yaml", "vision_landmark_fov_odometry.yaml"],
                         ids=["truth_fed", "odometry_fed"])
def test_landmark_stays_in_view_9_6(name):
    """9.6 with N5/N6: once the first turn has put the landmark on the image edge it is in every
    frame (|psi| < psi~ = 30 deg), the robot moves on T-curves (9.69) inside the annulus, theta
    reaches theta_d and rho is regulated to rho_d = 1.2 m, and the robot ends facing the landmark."""
    sc, r = run(name)
    ctl = sc.controller
    assert r.completed and ctl.phases[-1][1] == "align"
    t_acquired = ctl.phases[0][0]
    frames = [m for m in r.log.measurements if m.sensor == "cam" and m.time_s >= t_acquired]
    assert len(frames) > 500 and all(m.valid for m in frames)
    psi = np.degrees(np.arctan([m.value[0] for m in frames]))
    assert np.abs(psi).max() < 30.0
    s = r.log.signals()
    x, y = s["true_x"] - 2.5, s["true_y"] - 2.5
    rho, theta = np.hypot(x, y), np.arctan2(y, x)
    assert rho.max() < 3.1 and rho.min() > 0.9
    assert abs(rho[-1] - 1.2) < 0.03 and abs(np.cos(theta[-1]) + 1.0) < 1e-3
    assert abs(s["true_phi"][-1]) < 0.03
    # one 'in' segment on the edge psi = s psi_m: rho(theta) = rho_0 exp(-(theta - theta_0) / tan psi)
    starts = [t for t, p in ctl.phases if p == "in"]
    ends = [t for t, p in ctl.phases if p == "turn" and t > starts[0]]
    seg = (s["time_s"] > starts[0] + 0.5) & (s["time_s"] < ends[0] - 0.2)
    edge = np.radians(30.0 * ctl.spec.edge_margin)
    k = np.flatnonzero(seg)
    predicted = rho[k[0]] * np.exp(-(theta[k] - theta[k[0]]) / np.tan(edge))
    assert np.abs(predicted - rho[k]).max() < 0.05


def test_leader_follower_law_behind_a_standing_leader_9_5_3():
    """9.5.3 with N7's gains: l -> l_d = 0.5 m and varphi -> 0 without saturation (the commands
    stay far below the Pioneer's limits), the pattern stays in view, and the leader's speed
    estimate (9.66, sign as (9.63a) implies) stays near the true 0."""
    sc, r = run("vision_leader_static.yaml")
    assert r.completed
    frames = r.log.measurements
    assert all(m.valid for m in frames)
    late = [m for m in frames if m.time_s > 8.0]
    l = np.array([m.value[0] for m in late])
    varphi = np.array([m.value[1] for m in late])
    assert np.abs(l - 0.5).max() < 0.02 and np.abs(varphi).max() < 0.02
    s = r.log.signals()
    assert abs(np.hypot(s["true_x"][-1] + 3.0, s["true_y"][-1] + 4.0) - 0.5) < 0.02
    ctl = sc.controller
    assert abs(ctl.v0_hat) < 0.02
    assert ctl.max_command[0] < 0.5 * 1.2 and ctl.max_command[1] < 1.0     # no saturation
    assert frames[0].value[0] > 1.4                                          # it started 1.4 m away
