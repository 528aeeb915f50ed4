"""Car-like controllers: C5 two-step parking (5.85-5.89, corrected 5.87), pure pursuit (2.57),
C10 flatness / dynamic extension (6.61-6.75, corrected 6.62/6.65), C11 point linearization."""
import numpy as np
import pytest

from control_helpers import build, rear_car, simulate
from wmr_sense.control.car_flatness import flat_inputs, steering_point, steering_point_jacobian
from wmr_sense.control.common import GainConditionWarning

GOAL = {"type": "goal", "pose": [0.0, 0.0, 0.0]}



def test_c5_step1_V_decreases_5_87_corrected_and_parks():
    rob = rear_car(60.0, 2000.0)
    spec = {"type": "car_parking", "speed_m_s": 0.3, "q1": 10.0, "K1": 2.0, "K2": 6.0, "steer_horizon_s": 0.005}
    ctl, ref = build(spec, rob, GOAL)
    dt = 0.005
    run = simulate(ctl, rob, ref, [2.0, 0.4, 0.2, 0.0], 20.0, dt)
    step1 = np.array([abs(x[1]) >= 0.01 or abs(x[2]) >= 0.01 for x in run.x])
    n1 = int(np.argmin(step1)) if not step1.all() else len(step1)
    y, phi = run.x[:n1, 1], run.x[:n1, 2]
    V = 0.5 * (10.0 * y**2 + phi**2)
    assert n1 > 100 and np.all(np.diff(V[20:]) <= 1e-6)
    # (5.87) corrected: phi' = -K1 phi - q1 v1 sinc(phi) y  (the book prints + q1 v1 ...)
    v1 = run.u[0, 0]
    dphi = np.gradient(phi, dt)
    corrected = -2.0 * phi - 10.0 * v1 * np.sinc(phi / np.pi) * y
    printed = -2.0 * phi + 10.0 * v1 * np.sinc(phi / np.pi) * y
    sl = slice(20, n1 - 5)
    assert np.max(np.abs(dphi[sl] - corrected[sl])) < 0.01
    assert np.max(np.abs(dphi[sl] - printed[sl])) > 0.05
    assert np.all(np.abs(run.x[-1, :3]) < 0.015), run.x[-1]     # y, phi: within step 1's tolerance
    assert np.all(np.abs(run.x[:, 3]) <= np.radians(60.0) + 1e-12)


def test_c5_direction_rule_and_gain_warning():
    rob = rear_car()
    with pytest.warns(GainConditionWarning, match="5.89"):
        ctl, ref = build({"type": "car_parking", "K2": 0.4, "q1": 1.0}, rob, GOAL)
    from wmr_sense.belief import Belief
    # robot at (2, 0.4) facing away from the goal (phi = 0): cos(eps - phi) > 0 -> reverse
    assert ctl.command(Belief(0, np.array([2.0, 0.4, 0.0, 0.0])), ref, 0.0)[0] < 0
    ctl.reset()
    assert ctl.command(Belief(0, np.array([2.0, 0.4, np.pi, 0.0])), ref, 0.0)[0] > 0


def test_pure_pursuit_follows_a_circle_within_steering_limits():
    rob = rear_car(30.0, 90.0)
    ctl, ref = build({"type": "pure_pursuit", "lookahead_m": 0.8, "speed_m_s": 0.5}, rob,
                     {"type": "circle", "center": [0, 0], "radius_m": 3.0, "speed_m_s": 0.5})
    run = simulate(ctl, rob, ref, [3.3, 0.0, np.pi / 2, 0.0], 25.0, 0.01, control_every=5)
    radius = np.hypot(run.x[:, 0], run.x[:, 1])
    assert np.max(np.abs(radius[-500:] - 3.0)) < 0.06     # pure pursuit cuts inside by ~L^2/(2R)
    assert np.all(np.abs(run.x[:, 3]) <= np.radians(30.0) + 1e-12)


def spline_ref():
    from wmr_sense.control.references import make_reference
    return make_reference({"type": "spline", "waypoints": [[0, 0], [2, 0.5], [4, -0.5], [6, 0.5]],
                           "speed_m_s": 0.5, "ramp_s": 2.0}, "<test>")


def test_6_65_flat_inputs_reproduce_the_path_open_loop_printed_does_not():
    rob = rear_car(89.0, 1e4)
    ref = spline_ref()
    D = 0.5
    for printed in (False, True):
        t0 = 2.5
        r = ref.sample(t0)
        phi, v1, psi, _ = flat_inputs(r.dp, r.ddp, r.dddp, D)
        x = np.array([r.pose[0], r.pose[1], phi, psi])
        dt = 0.004
        for k in range(1250):
            t = t0 + k * dt
            r = ref.sample(t)
            _, v1, _, v2 = flat_inputs(r.dp, r.ddp, r.dddp, D)
            if printed:   # (6.65) as printed: second derivatives in the first bracket
                cross = r.ddp[1] * r.dp[0] - r.ddp[0] * r.dp[1]
                num = D * v1 * (cross * v1**2 - 3 * cross * (r.dp @ r.ddp))
                v2 = num / (v1**6 + D**2 * cross**2)
            x = rob.step(x, [v1, v2], dt)
        err = np.hypot(*(x[:2] - ref.sample(t0 + 1250 * dt).pose[:2]))
        if printed:
            assert err > 0.05
        else:
            assert err < 2e-3


def test_c10_tracks_a_spline_from_an_offset():
    rob = rear_car(45.0, 300.0)
    ref = spline_ref()
    ctl, _ = build({"type": "car_dynamic_extension"}, rob, GOAL)
    r = ref.sample(2.0)
    phi, _, psi, _ = flat_inputs(r.dp, r.ddp, r.dddp, 0.5)
    run = simulate(ctl, rob, _Shift(ref, 2.0), [r.pose[0] - 0.1, r.pose[1] + 0.1, phi, psi], 6.0, 0.004)
    err = [np.hypot(*(x[:2] - ref.sample(2.0 + t).pose[:2])) for t, x in zip(run.t, run.x)]
    assert err[-1] < 5e-3 and err[-1] < 0.05 * err[0]


class _Shift:
    """The reference started ``t0`` seconds in (so the car starts already moving)."""

    def __init__(self, ref, t0):
        self.ref, self.t0 = ref, t0

    def sample(self, t):
        return self.ref.sample(t + self.t0)


def test_c11_jacobian_and_error_decay():
    D, L = 0.5, 0.3
    s = np.array([0.2, -0.1, 0.4, 0.3])
    u, h = np.array([0.6, 0.8]), 1e-6
    rob = rear_car(89.0, 1e4)
    fd = (steering_point(rob.step(s, u, h), D, L) - steering_point(s, D, L)) / h
    H = steering_point_jacobian(s[2], s[3], D, L)
    assert fd == pytest.approx(H @ u, abs=1e-4)
    assert np.linalg.det(H) == pytest.approx(L / np.cos(s[3]))
    rob = rear_car(80.0, 1e4)
    ctl, ref = build({"type": "car_point_linearization", "L_m": 0.3, "k_p1": 1.0, "k_p2": 2.0}, rob,
                     {"type": "line", "start": [0.0, 0.0], "speed_m_s": 0.5})
    run = simulate(ctl, rob, ref, [-0.9, 0.2, 0.0, 0.0], 3.0, 0.001)
    e = np.array([ref.sample(t).pose[:2] - steering_point(x, D, 0.3) for t, x in zip(run.t, run.x)])
    assert e == pytest.approx(e[0] * np.exp(-np.outer(run.t, [1.0, 2.0])), abs=2e-3)


def test_6_62_heading_needs_atan2_and_5_6_1_eps_needs_atan2():
    """(6.62) phi = atan2(y', x') (the printed tan^-1 gives the wrong half-plane when driving
    toward -x); Sec 5.6.1 eps = atan2(y, x) (the printed tg(y/x) flips the direction rule)."""
    dp, ddp, dddp = np.array([-0.5, 0.1]), np.zeros(2), np.zeros(2)
    phi = flat_inputs(dp, ddp, dddp, 0.5)[0]
    assert phi == pytest.approx(np.arctan2(0.1, -0.5))
    assert abs(np.arctan(0.1 / -0.5) - phi) > 3.0
    x, y, heading = -2.0, 0.4, 0.0            # behind the goal, facing it
    rule = lambda eps: np.cos(eps - heading) > 0   # True -> reverse
    assert not rule(np.arctan2(y, x))              # atan2: drive forward toward the goal
    assert rule(np.tan(y / x))                     # printed: would reverse away from it
