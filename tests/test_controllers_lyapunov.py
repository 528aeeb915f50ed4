"""C1 (5.57, 5.58a) and its Remark-2 generalization (5.58c-e): Lyapunov decrease along the
closed loop, the book's V' identity, and the (5.58d) sign misprint."""
import numpy as np
import pytest

from control_helpers import build, diff_drive, simulate
from wmr_sense.control.lyapunov import robot_frame_error

CIRCLE = {"type": "circle", "center": [0.0, 0.0], "radius_m": 1.0, "speed_m_s": 0.5}


def errors(run, ref):
    return np.array([robot_frame_error(x[:3], ref.sample(t).pose) for t, x in zip(run.t, run.x)])


@pytest.mark.parametrize("K_y", [None, 3.0])
def test_c1_V_non_increasing_and_matches_5_56(K_y):
    spec = {"type": "lyapunov_tracking", "K_x": 2.0, "K_phi": 3.0}
    if K_y is not None:
        spec["K_y"] = K_y
    ctl, ref = build(spec, diff_drive(), CIRCLE)
    run = simulate(ctl, diff_drive(), ref, [0.3, -0.4, 0.5], 8.0, 0.002)
    e = errors(run, ref)
    ky = 1.0 if K_y is None else K_y
    V = 0.5 * (e[:, 0] ** 2 + e[:, 1] ** 2) + (1 - np.cos(e[:, 2])) / ky
    assert np.all(np.diff(V) <= 1e-9)
    assert V[-1] < 1e-2 * V[0]
    # V' = -(K_x x~^2 + (K_phi/K_y) sin^2 phi~) (5.56 / 5.58b), against a finite difference
    Vdot = np.gradient(V, run.t)
    pred = -(2.0 * e[:, 0] ** 2 + (3.0 / ky) * np.sin(e[:, 2]) ** 2)
    assert np.max(np.abs(Vdot[5:-5] - pred[5:-5])) < 2e-3 * np.max(np.abs(pred))


def test_c1_drives_a_car_through_twist_to_input():
    from control_helpers import rear_car

    car = rear_car(40.0, 120.0)
    ctl, ref = build({"type": "lyapunov_tracking", "K_x": 1.0, "K_phi": 2.0}, car,
                     {"type": "line", "start": [0, 0], "speed_m_s": 0.5})
    run = simulate(ctl, car, ref, [0.0, 0.3, 0.0, 0.0], 20.0, 0.01)
    e = errors(run, ref)
    assert np.hypot(e[-1, 0], e[-1, 1]) < 0.1 * 0.3
    assert np.max(np.abs(run.x[:, 3])) <= np.radians(40) + 1e-9


def _general_run(printed: bool):
    """Remark 2 law with mu = 1.5; ``printed`` uses the book's u2 = omega - omega_d definition."""
    from wmr_sense.belief import Belief

    Kp, Kq, mu = 1.0, 2.0, 1.5
    ctl, ref = build({"type": "lyapunov_tracking_general", "K_p": Kp, "K_q": Kq, "mu": mu},
                     diff_drive(), CIRCLE)
    robot = diff_drive()
    x = np.array([0.6, -0.5, 1.0])
    dt, Vs = 0.004, []
    for k in range(1250):
        t = k * dt
        ex, ey, ep = robot_frame_error(x, ref.sample(t).pose)
        P = ex * ex + ey * ey
        Vs.append(Kp * P ** mu + Kq * (1 - np.cos(ep)))
        u = ctl.command(Belief(t, x), ref, t)
        if printed:  # omega = omega_d + u2 with the same u2 expression (book's definition)
            wd = ref.sample(t).twist[1]
            u2 = -(2 * Kp / Kq) * mu * P ** (mu - 1) * ref.sample(t).twist[0] * ey - Kq * np.sin(ep)
            u = np.array([u[0], wd + u2])
        x = robot.step(x, u, dt)
    return np.array(Vs)


def test_remark2_corrected_sign_decreases_V_printed_sign_does_not():
    good, bad = _general_run(False), _general_run(True)
    assert np.all(np.diff(good) <= 1e-9) and good[-1] < 0.01 * good[0]
    assert np.any(np.diff(bad) > 1e-4) and bad[-1] > 0.1 * bad[0]


def test_kinematic_law_on_a_torque_plant_is_a_config_error():
    from control_helpers import dynamic_diff_drive
    from wmr_sense.errors import ConfigError

    with pytest.raises(ConfigError, match="torque"):
        build({"type": "lyapunov_tracking"}, dynamic_diff_drive(), CIRCLE)
    with pytest.raises(ConfigError, match="drives"):
        build({"type": "lyapunov_backstepping"}, diff_drive(), CIRCLE)
