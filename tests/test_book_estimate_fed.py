"""The dynamic book examples fed by an EKF (scenarios/book/*_ekf.yaml): each twin runs twice with
the same seed, estimate-fed and truth-fed (the sensors and the filter draw the same noise, only
what the law reads differs).  Every test checks that the filter stays consistent (NEES share in
band, no divergence or any other event), that the estimate-fed run tracks within a tolerance of
the truth-fed one, scaled by the filter's own position RMSE sigma_e (the true tracking error of
a perfect law fed by the estimate is about that error), and the example's book behaviour."""
import warnings
from pathlib import Path

import numpy as np
import pytest

from wmr_sense.control.chained import brockett_from_chain, unicycle_chain
from wmr_sense.control.common import goal_frame_pose
from wmr_sense.control.dynamic_invariant import invariant_s3
from wmr_sense.sim.metrics import robot_frame_errors
from wmr_sense.sim.loop import run_loop
from wmr_sense.sim.run import summarize
from wmr_sense.sim.scenario import load_scenario

BOOK = Path(__file__).resolve().parent.parent / "scenarios" / "book"


def run(stem, feedback, folder=BOOK, **overrides):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = load_scenario(folder / f"{stem}_ekf.yaml", dict(overrides, feedback=feedback))
    result = run_loop(sc)
    s = summarize(sc, result)
    assert s["completed"] and s["events"] == [], s["events"]
    sig = result.log.signals()
    err = np.hypot(sig["true_x"] - sig["ref_x"], sig["true_y"] - sig["ref_y"])
    return s["metrics"], sig, err


def twins(stem, folder=BOOK, **overrides):
    """(estimate-fed, truth-fed) runs of ``folder/stem_ekf.yaml``; the estimate-fed filter is
    consistent.  Returns the metrics, signals and truth-vs-reference position errors of both, and
    sigma_e."""
    est, truth = run(stem, "estimate", folder, **overrides), run(stem, "truth", folder, **overrides)
    m = est[0]
    assert m["consistent"] and m["nees_share_in_band"] > 0.85 and m["gate_rejections"] == 0
    return est, truth, m["position_rmse_m"]


def rms(e):
    return float(np.sqrt(np.mean(e ** 2)))


def settle_time(t, e, tol):
    """The last time |e| exceeds ``tol``."""
    bad = np.nonzero(np.abs(e) > tol)[0]
    return float(t[bad[-1]]) if len(bad) else 0.0


def test_t1_mrac_settles_from_the_estimate_as_from_the_truth():
    """T1: the robot-frame errors settle (2 cm) at the book's 3 s truth-fed; estimate-fed within
    2 cm + 3 sigma_e by 3.5 s; RMS within 2 sigma_e of the truth-fed run."""
    (_, sig_e, err_e), (_, sig_t, err_t), s = twins("t1_mrac_line")
    assert s < 0.02
    t = sig_t["time_s"]
    e_t, e_e = robot_frame_errors(sig_t), robot_frame_errors(sig_e)
    assert max(settle_time(t, e_t[:, k], 0.02) for k in (0, 1)) == pytest.approx(3.0, abs=0.3)
    assert max(settle_time(t, e_e[:, k], 0.02 + 3 * s) for k in (0, 1)) < 3.5
    assert abs(rms(err_e) - rms(err_t)) < 2 * s and err_e[-1] < 3 * s


@pytest.mark.parametrize("case, book_s", [("line", 2.0), ("circle", 1.5)])
def test_t2_adaptive_backstepping_reaches_from_the_estimate(case, book_s):
    """T2: the reaching time (error last above 5 cm, + 2 sigma_e estimate-fed) within 30 % of the
    book's, estimate-fed within 0.3 s of truth-fed; RMS within 2 sigma_e; the line case backs up first."""
    (_, sig_e, err_e), (_, sig_t, err_t), s = twins(f"t2_adaptive_backstepping_{case}", duration_s=5.0)
    t = sig_t["time_s"]
    t_truth, t_est = settle_time(t, err_t, 0.05), settle_time(t, err_e, 0.05 + 2 * s)
    assert t_truth == pytest.approx(book_s, rel=0.3) and t_est == pytest.approx(t_truth, abs=0.3)
    assert abs(rms(err_e) - rms(err_t)) < 2 * s and err_e[-1] < 3 * s
    early = sig_e["true_v"][t < 0.5]
    assert early.min() < -0.5 if case == "line" else early.min() > -0.05


def test_t5a_escapes_the_singular_start_and_parks_from_the_estimate():
    """T5a: from the singular set the escape (6.132) drives straight ahead at b = 1 m/s^2 (the
    first second, as truth-fed), then the law parks: within 5 cm at 25 s (truth-fed 1.2 cm).
    Past ~25 s the estimate-fed robot wanders about the goal (docs/controllers.md)."""
    (_, sig_e, err_e), (_, sig_t, err_t), s = twins("t5a_parallel_parking_dynamic", duration_s=25.0)
    t = sig_e["time_s"]
    first = t <= 1.0
    assert sig_e["true_v"][first] == pytest.approx(t[first], abs=0.05)          # v = b t
    assert np.abs(sig_e["true_omega"][first]).max() < 0.02
    assert err_t[-1] < 0.02 and err_e[-1] < 0.05
    assert abs(rms(err_e) - rms(err_t)) < 3 * s


def true_s3(sig, goal, k1):
    """s3 of (6.123), corrected, from the true state in the goal frame."""
    out = []
    for x, y, phi, v, w in zip(*(sig[f"true_{n}"] for n in ("x", "y", "phi", "v", "omega"))):
        z = unicycle_chain(goal_frame_pose(np.array([x, y, phi]), goal))
        out.append(invariant_s3(brockett_from_chain(z), (w, v - w * z[2]), k1))
    return np.array(out)


def test_t5c_s3_decays_as_the_book_until_the_estimate_noise_floor():
    """T5c at the book's dt = 0.01 s: truth-fed the true s3 (corrected (6.123)) decays as
    s3(0) e^{-3t} (fitted rate within 5 %, every sample within 20 %); estimate-fed it decays at
    least as fast down to a floor of 4 sigma_e from the start (the filter's twist starts at the
    start velocity (-1, 1); from rest, the first command kicked s3 up by 16 %).  The run is 3.5 s
    long: the law then drives off the goal (k2 s3 / x1 with the estimate's s3 error as x1 -> 0;
    docs/controllers.md)."""
    (_, sig_e, err_e), (_, sig_t, err_t), s = twins("t5c_extended_integrator")
    goal = np.array([1.0, -1.5, 0.0])
    t = sig_e["time_s"]
    s3_t, s3_e = true_s3(sig_t, goal, 1.5), true_s3(sig_e, goal, 1.5)
    book = s3_t[0] * np.exp(-3.0 * t)
    assert np.polyfit(t, np.log(np.abs(s3_t)), 1)[0] == pytest.approx(-3.0, rel=0.05)
    assert np.all(np.abs(s3_t / book - 1.0) < 0.2)
    assert np.all(np.abs(s3_e) <= 1.05 * np.abs(book) + 4 * s)
    assert abs(s3_e[t == 1.0][0]) < 0.1 * abs(book[0])
    # the robot comes in from 3 m; estimate-fed its path strays from truth-fed's by a few
    # sigma_e (5-7 sigma_e over seeds 1-6: the law divides by x1 = phi, which the estimate's error
    # perturbs); estimate-fed it ends within 5 % of the start distance (truth-fed 7 cm)
    assert err_t[-1] < 0.08 and err_e[-1] < 0.05 * err_e[0]
    assert np.abs(err_e - err_t).max() < 10 * s


@pytest.mark.parametrize("stem", ["t7_omni_resolved_acceleration", "t8_omni_computed_torque"])
def test_t7_t8_omni_track_from_the_estimate(stem):
    """T7/T8 (Tables 5.1/5.2), through the start of the heading turn (14 s): truth-fed the azimuth
    line is tracked to 1e-4 m; estimate-fed the tracking error stays within 3 sigma_e (the
    estimate's own error) and the heading follows phi_d within 0.02 rad of the truth-fed run."""
    (_, sig_e, err_e), (_, sig_t, err_t), s = twins(stem, duration_s=14.0)
    assert err_t.max() < 1e-4 and s < 0.01
    assert err_e.max() < 3 * s and rms(err_e) < 2 * s
    heading_err = [np.abs(sig["true_phi"] - sig["ref_phi"]).max() for sig in (sig_e, sig_t)]
    assert sig_e["ref_phi"][-1] > 0.5 and heading_err[0] < heading_err[1] + 0.02


def test_t11_backstepping_proxy_tracks_from_the_estimate_as_from_the_truth():
    """T11 proxy (C2), one speed period and a half: estimate-fed RMS and final error within
    2 sigma_e of the truth-fed run."""
    (_, _, err_e), (_, _, err_t), s = twins("t11_backstepping_proxy", duration_s=7.5)
    assert abs(rms(err_e) - rms(err_t)) < 2 * s and abs(err_e[-1] - err_t[-1]) < 2 * s


def brockett(sig, goal):
    """(x1, x2, x3) of (2.64) from the true pose in the goal frame: P = x1^2 + x2^2, s = x3."""
    return np.array([brockett_from_chain(unicycle_chain(goal_frame_pose(np.array(p), goal)))
                     for p in zip(sig["true_x"], sig["true_y"], sig["true_phi"])])


def decay_rate(t, y):
    return float(np.polyfit(t, np.log(np.abs(y)), 1)[0])


def test_t5b_P_and_s_decay_as_the_book_down_to_the_estimate_noise_floor():
    """T5b (C13, k1 = 4, k2 = 10, the book's dt = 0.01 s) along the true pose: truth-fed P and s
    decay at rates within 5 % of the book's -8 and -10 /s (each sample within 25 % of P(0) e^{-8t},
    s(0) e^{-10t} over 0.8 s); estimate-fed P decays at the book's rate too, |s| stays below
    1.1 |s(0)| e^{-10t} + 3 sigma and sqrt(P) below sqrt(P(0) e^{-8t}) + 10 sigma (sigma: the
    filter's position RMSE after the 60 m/s start, t > 0.5 s).  Estimate-fed the robot does not
    park: P -> 0 lets the k2 s x2 / P terms amplify the estimate's s error and it keeps moving
    within 10 sigma of the goal (docs/controllers.md)."""
    (_, sig_e, _), (_, sig_t, _), _ = twins("t5b_invariant_manifold")
    goal = np.array([-1.8, -2.0, 0.0])
    t = sig_t["time_s"]
    early = t < 0.8
    est_err = np.hypot(sig_e["est_x"] - sig_e["true_x"], sig_e["est_y"] - sig_e["true_y"])
    sigma = rms(est_err[t > 0.5])
    assert sigma < 0.015
    for sig in (sig_t, sig_e):
        b = brockett(sig, goal)
        P, s = b[:, 0] ** 2 + b[:, 1] ** 2, b[:, 2]
        assert P[0] == pytest.approx(9.22390, abs=1e-5) and s[0] == pytest.approx(-3.00549, abs=1e-5)
        P_book, s_book = P[0] * np.exp(-8.0 * t), s[0] * np.exp(-10.0 * t)
        assert decay_rate(t[early], P[early]) == pytest.approx(-8.0, rel=0.05)
        if sig is sig_t:
            assert decay_rate(t[early], s[early]) == pytest.approx(-10.0, rel=0.05)
            assert np.all(np.abs(P[early] / P_book[early] - 1.0) < 0.25)
            assert np.all(np.abs(s[early] / s_book[early] - 1.0) < 0.25)
            assert np.sqrt(P[-1]) < 1e-4
        else:
            assert np.all(np.abs(s) <= 1.1 * np.abs(s_book) + 3 * sigma)
            assert np.all(np.sqrt(P) <= np.sqrt(P_book) + 10 * sigma)
    dist = np.hypot(sig_e["true_x"] - goal[0], sig_e["true_y"] - goal[1])
    assert dist[t > 1.0].max() < 10 * sigma and dist[-1] > 1e-3


def test_t6_car_parks_from_the_estimate_within_its_steering_limits():
    """T6 (C16, g = (-30, -84)) on robots/car.yaml, 4 s: after the speed-limited start x1 = x - x_goal
    decays at k1 = 2 /s (fitted over 1-3.5 s while |x1| > 10 sigma_e, within 5 %) in both runs; the 5 cm approach time
    estimate-fed within 0.1 s of truth-fed; truth-fed 1.4 mm from the goal, estimate-fed within
    sigma_e of that.  Both keep |psi| <= 35 deg, |psi'| <= 60 deg/s; estimate-fed the steering
    reaches its limit as x1 -> 0 (z = (s3/x1, s4/x1^2) amplifies the estimate's error) while
    v1 = -k1 x1 -> 0.  The filter's psi is the encoders' steering angle (0.1 deg resolution)."""
    (_, sig_e, _), (_, sig_t, _), s = twins("t6_car_invariant_manifold", duration_s=4.0)
    goal = np.array([1.0, -2.0])
    t = sig_t["time_s"]
    fit = (t > 1.0) & (t < 3.5)
    d = [np.hypot(sig["true_x"] - goal[0], sig["true_y"] - goal[1]) for sig in (sig_e, sig_t)]
    for sig in (sig_e, sig_t):
        x1 = sig["true_x"] - goal[0]
        clear = fit & (np.abs(x1) > 10 * s)        # estimate-fed, x1 ~ sigma_e is the filter's error
        assert decay_rate(t[clear], x1[clear]) == pytest.approx(-2.0, rel=0.05)
        psi = sig["true_psi"]
        assert np.abs(psi).max() <= np.radians(35.0) + 1e-9
        assert np.abs(np.diff(psi) / np.diff(t)).max() <= np.radians(60.0) * (1 + 1e-9)
        assert np.abs(sig["est_psi"] - psi).max() <= np.radians(0.05) + 1e-9
    assert d[1][-1] < 2e-3 and d[0][-1] < d[1][-1] + s
    assert settle_time(t, d[0], 0.05) == pytest.approx(settle_time(t, d[1], 0.05), abs=0.1)
    assert np.abs(sig_t["true_psi"]).max() < np.radians(10.0)
