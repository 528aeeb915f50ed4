"""The controller scenarios fed by an EKF (scenarios/controllers/*_ekf.yaml), run as the book
twins are (tests/test_book_estimate_fed.py): estimate-fed and truth-fed with the same seed, the
filter consistent, the estimate-fed run within stated multiples of the filter's position RMSE
sigma_e of the truth-fed one, and each law's own behaviour evaluated on the true state."""
from pathlib import Path

import numpy as np
import pytest

from test_book_estimate_fed import rms, settle_time, twins
from wmr_sense.control.lyapunov import robot_frame_error
from wmr_sense.control.references import make_reference
from wmr_sense.geometry import wrap_angle

CONTROLLERS = Path(__file__).resolve().parent.parent / "scenarios" / "controllers"
U = 0.05   # the boundary layer of the C19/C20 twins


def test_c9_error_decays_with_the_triple_pole_from_the_estimate():
    """C9 on the torque plant, K = (8, 12, 6): the error dynamics (6.56) are (s + 2)^3.  From a
    0.15 m lateral offset at rest the truth-fed error stays below the envelope
    e0 (1 + 2t + 2t^2) e^{-2t} + 1 mm and is 0.1 mm at 6 s; estimate-fed it stays below the
    envelope + 3 sigma_e, ends within 2 sigma_e and its RMS within sigma_e of the truth-fed run."""
    (_, sig_e, err_e), (_, sig_t, err_t), s = twins("c9_dynamic_linearization", CONTROLLERS, duration_s=6.0,
                                                   start_pose=[-4.5, -1.6, 0.0])
    t = sig_t["time_s"]
    assert err_t[0] == pytest.approx(0.15, abs=1e-9) and s < 0.015
    envelope = 0.15 * (1 + 2 * t + 2 * t ** 2) * np.exp(-2 * t)
    assert np.all(err_t <= envelope + 1e-3) and err_t[-1] < 2e-4
    assert np.all(err_e <= envelope + 3 * s) and err_e[-1] < 2 * s
    assert abs(rms(err_e) - rms(err_t)) < s


def c19_surfaces(sig, ref, L0=1.0, L1=2.0, L2=2.0):
    """(7.78)-(7.80b,c) on the true state: s1 = e1' + L1 e1, s2 = e3' + L2 e3 + L0 |e2| sgn(e3);
    also |e2|, so that the jump 2 L0 |e2| of s2 as e3 changes sign can be allowed for."""
    s, jump = [], []
    for t, x, y, phi, v, w in zip(*(sig[k] for k in ("time_s", "true_x", "true_y", "true_phi", "true_v", "true_omega"))):
        r = ref.sample(t)
        (xd, yd, phd), (vd, wd) = r.pose, r.twist
        c, sn = np.cos(phd), np.sin(phd)
        e1, e2, e3 = c * (x - xd) + sn * (y - yd), -sn * (x - xd) + c * (y - yd), float(wrap_angle(phi - phd))
        s.append([v * np.cos(e3) + wd * e2 - vd + L1 * e1, w - wd + L2 * e3 + L0 * abs(e2) * np.sign(e3)])
        jump.append(L0 * abs(e2))
    return np.array(s), np.array(jump)


def c20_surfaces(sig, ref, o, L1=2.0, L2=2.0):
    """(7.87), (7.92a,b) on the true state: s1 = l~' + L1 l~, s2 = phi~' + L2 phi~ + |psi~| sgn(phi~);
    also |psi~| (s2 jumps by 2 |psi~| as phi~ changes sign)."""
    s, jump = [], []
    for t, x, y, phi, v, w in zip(*(sig[k] for k in ("time_s", "true_x", "true_y", "true_phi", "true_v", "true_omega"))):
        r = ref.sample(t)
        (xd, yd, phd), (vd, wd) = r.pose, r.twist
        l, psi = np.hypot(x - o[0], y - o[1]), np.arctan2(y - o[1], x - o[0])
        ld, psid = np.hypot(xd - o[0], yd - o[1]), np.arctan2(yd - o[1], xd - o[0])
        phit, psit = float(wrap_angle(phi - phd)), float(wrap_angle(psi - psid))
        s.append([v * np.cos(psi - phi) - vd * np.cos(psid - phd) + L1 * (l - ld), w - wd + L2 * phit + abs(psit) * np.sign(phit)])
        jump.append(abs(psit))
    return np.array(s), np.array(jump)


@pytest.mark.parametrize("stem, reach_s, duration", [("c19_sliding_mode", 0.31, 4.0), ("c20_polar_sliding_mode", 0.24, 5.0)])
def test_sliding_surfaces_reach_the_boundary_layer_from_the_estimate(stem, reach_s, duration):
    """C19/C20 under a -3 N push and a 20 % model mismatch, 4 s (C20 5 s: over its first 3-4 s
    the filter's NEES is in band only 80-85 % of the time, 88 % by 5 s): s1 enters the boundary layer
    |s1| < U at the same time in both runs (within 0.05 s) and stays inside it; s2 stays within
    U + its own jump term after 1 s truth-fed (L0 |e2| for C19, |psi~| for C20: the surfaces
    (7.80c)/(7.92b) are discontinuous where the heading error changes sign), within 2 U + that term
    estimate-fed (the estimated omega comes from 2 ms encoder increments: one count is 0.2 rad/s);
    the tracking error within 2 sigma_e of the truth-fed run at every sample."""
    (_, sig_e, err_e), (_, sig_t, err_t), s = twins(stem, CONTROLLERS, duration_s=duration)
    if stem == "c19_sliding_mode":
        ref = make_reference({"type": "circle", "center": [0.25, -2.75], "radius_m": 1.5, "speed_m_s": 0.5}, "test")
        surfaces = lambda sig: c19_surfaces(sig, ref)
    else:
        ref = make_reference({"type": "line", "start": [-2.5, -2.5], "heading_deg": 0, "speed_m_s": 0.5}, "test")
        surfaces = lambda sig: c20_surfaces(sig, ref, (-5.5, -3.5))
    t = sig_t["time_s"]
    late = t > 1.0
    for sig, width in ((sig_t, U), (sig_e, 2 * U)):
        S, jump = surfaces(sig)
        assert abs(S[0, 0]) > 5 * U
        assert settle_time(t, S[:, 0], U) == pytest.approx(reach_s, abs=0.05)
        assert np.all(np.abs(S[late, 1]) <= width + jump[late])
    assert np.all(np.abs(err_e - err_t) < 2 * s) and s < 0.015


def test_c1_general_V_decreases_from_the_estimate_as_from_the_truth():
    """C1 Remark 2 (5.58c-e), K_p = 1, K_q = 2, mu = 1.5, 10 s on a unit circle: truth-fed
    V = K_p P^mu + K_q (1 - cos phi~) on the true errors never increases and falls by 1e-4;
    estimate-fed it rises only by less than 1e-5 (near its floor) and ends within 3 times the
    truth-fed value; the final and RMS errors within sigma_e of the truth-fed run."""
    (_, sig_e, err_e), (_, sig_t, err_t), s = twins("c1_general_lyapunov", CONTROLLERS)
    V = []
    for sig in (sig_t, sig_e):
        e = np.array([robot_frame_error(np.array(p), np.array(r)) for p, r in
                      zip(zip(sig["true_x"], sig["true_y"], sig["true_phi"]), zip(sig["ref_x"], sig["ref_y"], sig["ref_phi"]))])
        V.append((e[:, 0] ** 2 + e[:, 1] ** 2) ** 1.5 + 2.0 * (1.0 - np.cos(e[:, 2])))
    V_t, V_e = V
    assert np.all(np.diff(V_t) <= 0.0) and V_t[-1] < 1e-4 * V_t[0]
    assert np.diff(V_e).max() < 1e-5 and V_e[-1] < 3 * V_t[-1]
    assert abs(err_e[-1] - err_t[-1]) < s and abs(rms(err_e) - rms(err_t)) < s and s < 0.01
