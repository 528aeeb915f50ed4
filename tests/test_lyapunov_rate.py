"""The exact time derivative of the C1 law (book Sec 5.4.1, (5.57)) that the backstepping stages
use, against a central finite difference of the law itself along real motion: the robot moves as a
unicycle with constant (v, omega), the reference with linearly changing (v_d, omega_d); the error
is recomputed from both poses with (5.52a,b), not from the error dynamics (5.53).

Kills mutants of c1_law_rate (wmr_sense/control/lyapunov.py): every term is exercised, with all
gains distinct and every error component non-zero.
"""
import numpy as np
import pytest

from wmr_sense.control.lyapunov import c1_law, c1_law_rate, robot_frame_error


def _unicycle(pose, v_of_t, w_of_t, t0, t1, n=400):
    """RK4 of x' = v cos phi, y' = v sin phi, phi' = omega from t0 to t1 (time-varying v, omega)."""
    def f(t, q):
        return np.array([v_of_t(t) * np.cos(q[2]), v_of_t(t) * np.sin(q[2]), w_of_t(t)])
    q, h = np.array(pose, float), (t1 - t0) / n
    for k in range(n):
        t = t0 + k * h
        k1 = f(t, q)
        k2 = f(t + h / 2, q + h / 2 * k1)
        k3 = f(t + h / 2, q + h / 2 * k2)
        k4 = f(t + h, q + h * k3)
        q = q + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return q


@pytest.mark.parametrize("K_y", [1.0, 2.5])
def test_c1_law_rate_is_the_time_derivative_of_the_law(K_y):
    K_x, K_phi = 1.3, 2.1
    robot0, ref0 = np.array([0.2, -0.1, 0.4]), np.array([0.9, 0.5, 1.1])
    v, w = 0.35, -0.45                         # the robot's actual (v, omega)
    vd0, wd0, dvd, dwd = 0.6, 0.3, 0.25, -0.4  # the reference twist and its rates at t = 0
    vd = lambda t: vd0 + dvd * t               # noqa: E731
    wd = lambda t: wd0 + dwd * t               # noqa: E731

    def law_at(t):
        robot = _unicycle(robot0, lambda s: v, lambda s: w, 0.0, t)
        ref = _unicycle(ref0, vd, wd, 0.0, t)
        return c1_law(robot_frame_error(robot, ref), vd(t), wd(t), K_x, K_phi, K_y)

    h = 1e-4
    numeric = (law_at(h) - law_at(-h)) / (2 * h)
    err = robot_frame_error(robot0, ref0)
    assert np.all(np.abs(err) > 0.1)
    exact = c1_law_rate(err, (vd0, wd0), (dvd, dwd), (v, w), K_x, K_phi, K_y)
    assert exact == pytest.approx(numeric, abs=1e-7)
    if K_y == 1.0:   # (5.57) itself: the default weight of both the law and its rate is 1
        assert np.array_equal(c1_law_rate(err, (vd0, wd0), (dvd, dwd), (v, w), K_x, K_phi), exact)
        assert np.array_equal(c1_law(err, vd0, wd0, K_x, K_phi), c1_law(err, vd0, wd0, K_x, K_phi, 1.0))


CIRCLE = {"type": "circle", "center": [0.0, 0.0], "radius_m": 1.0, "speed_m_s": 0.5}
GENERAL = {"type": "lyapunov_tracking_general", "K_p": 0.8, "K_q": 2.3, "mu": 1.7, "F_gain": 1.7, "G_gain": 0.6}


def test_remark2_law_gives_the_promised_lyapunov_rate():
    """Remark 2 (5.58c-e) with every gain distinct from 1: along the real motion (the robot on the
    commanded (v, omega), the reference on its circle) the central difference of
    V = K_p P^mu + K_q (1 - cos phi~) equals -2 mu^2 K_p^2 F P^(mu-1) x~^2 - K_q^2 G sin^2 phi~.
    Kills mutants of the gains, powers and signs in LyapunovTrackingGeneral.command."""
    from control_helpers import build, diff_drive
    from wmr_sense.belief import Belief

    Kp, Kq, mu, F, G = (GENERAL[k] for k in ("K_p", "K_q", "mu", "F_gain", "G_gain"))
    ctl, ref = build(GENERAL, diff_drive(), CIRCLE)
    x0 = np.array([0.2, 0.3, 0.5])
    v, w = ctl.command(Belief(0.0, x0), ref, 0.0)

    def V(t):
        x = _unicycle(x0, lambda s: v, lambda s: w, 0.0, t)
        ex, ey, ep = robot_frame_error(x, ref.sample(t).pose)
        return Kp * (ex * ex + ey * ey) ** mu + Kq * (1 - np.cos(ep))

    h = 1e-4
    numeric = (V(h) - V(-h)) / (2 * h)
    ex, ey, ep = robot_frame_error(x0, ref.sample(0.0).pose)
    P = ex * ex + ey * ey
    assert min(abs(ex), abs(ey), abs(ep)) > 0.1 and abs(P - 1.0) > 0.1
    promised = -2 * mu**2 * Kp**2 * F * P ** (mu - 1) * ex**2 - Kq**2 * G * np.sin(ep) ** 2
    assert numeric == pytest.approx(promised, rel=1e-6)


def test_remark2_law_hands_the_belief_state_to_a_steered_drive():
    """The same (v, omega) drives a car through its twist_to_input, which needs the steering angle
    from the belief's state. Kills: ``state=belief.state`` dropped in LyapunovTrackingGeneral.command."""
    from control_helpers import build, diff_drive, rear_car
    from wmr_sense.belief import Belief

    car = rear_car()
    ctl_car, ref = build(GENERAL, car, CIRCLE)
    ctl_uni, _ = build(GENERAL, diff_drive(), CIRCLE)
    state = np.array([0.6, -0.5, 1.0, 0.2])
    v, w = ctl_uni.command(Belief(0.0, state[:3]), ref, 0.0)
    got = ctl_car.command(Belief(0.0, state), ref, 0.0)
    assert np.array_equal(got, car.twist_to_input(v, w, state=state))
