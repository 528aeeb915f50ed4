"""Book 9.5.3 / 13.7 with a moving leader: two Pioneers, the follower's law closed through its
rendered images of the four-mark pattern on the leader's back (slow: 300 frames)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from wmr_sense.sim.loop import Simulation
from wmr_sense.sim.scenario import load_scenario

pytestmark = pytest.mark.slow
SCENARIO = Path(__file__).resolve().parent.parent / "scenarios" / "vision_leader_moving.yaml"
LEADER_SPEED = 0.15            # m/s, the leader's reference
PATTERN_X = -0.2415            # the marks' plane in the leader's frame (m behind its centre)


def test_leader_follower_behind_a_moving_leader_9_5_3():
    """N7's gains: l -> 0.5 m and varphi, phi -> 0 while the leader drives away at 0.15 m/s, with
    no saturation, and the leader's speed estimate (9.66) near the true speed."""
    sc = load_scenario(SCENARIO)
    r = Simulation(sc).run()
    assert r.completed and not r.log.events and not r.others["leader"].log.events
    frames = r.log.measurements
    assert all(m.valid for m in frames)                 # the pattern never left the image
    assert frames[0].value[0] > 0.9
    late = [m for m in frames if m.time_s > 12.0]
    l, varphi, phi = (np.array([m.value[i] for m in late]) for i in range(3))
    assert np.abs(l - 0.5).max() < 0.02 and np.abs(varphi).max() < 0.02
    # phi from the marks' image heights (9.60)-(9.61) carries the pixel noise: near 0 on average
    assert abs(phi.mean()) < 0.01 and np.abs(phi).max() < 0.08
    # the same from the two robots' true poses: the camera 0.5 m behind the pattern's centre
    me, lead = r.log.signals(), r.others["leader"].log.signals()
    px = lead["true_x"] + PATTERN_X * np.cos(lead["true_phi"])
    py = lead["true_y"] + PATTERN_X * np.sin(lead["true_phi"])
    dist = np.hypot(me["true_x"] - px, me["true_y"] - py)
    end = me["time_s"] > 12.0
    assert np.abs(dist[end] - 0.5).max() < 0.02
    heading = np.angle(np.exp(1j * (me["true_phi"] - lead["true_phi"])))       # the true relative phi
    assert np.abs(heading[end]).max() < 0.03
    assert lead["true_x"][-1] - lead["true_x"][0] > 0.9 * LEADER_SPEED * 30.0    # the leader did move
    ctl = sc.controller
    assert abs(ctl.v0_hat - LEADER_SPEED) < 0.02
    assert ctl.max_command[0] < 0.5 * 1.2 and ctl.max_command[1] < 1.0          # far from the limits
