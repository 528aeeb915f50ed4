"""Documented rules probed exactly at their boundaries, where an off-by-one comparison
(``>=`` vs ``>``, floor vs round, W/2 vs (W-1)/2) changes the answer and nothing else does.

Each test names the planted mutant it kills; the truths are the documented rules themselves
(the sonar's "psi <= critical angle returns rho", the gate's "NIS at most the quantile", the
encoder's floor of the count, pixel centres at integer coordinates), evaluated by hand.
"""
import math

import numpy as np
import pytest

from sensor_helpers import robot, sensor, truth
from wmr_sense.estimators.gating import NISGate, chi2_quantile
from wmr_sense.sensors import kernels
from wmr_sense.sensors.cameras.pinhole import PinholeCamera


# ---------------------------------------------------------------- sonar: the critical angle
def _one_specular_hit(cos_crit: float, rho: float = 0.5, dist: float = 2.0):
    """One primary ray along d = (-0.6, 0.8, 0) meeting a specular wall of normal (1, 0, 0) at
    ``dist``: the incidence cosine -d.n is 0.6 exactly in binary floating point."""
    first_r, first_e, first_k = np.full(1, np.inf), np.full(1, -1, np.int64), np.full(1, -1, np.int64)
    out = kernels.echo_phase(
        np.zeros(1, np.int64), np.ones(1), np.zeros(1, np.int64), np.zeros(1), np.ones(1),
        np.array([[-0.6, 0.8, 0.0]]), True, np.array([dist]), np.array([[-1.2, 1.6, 0.0]]),
        np.array([[1.0, 0.0, 0.0]]), np.zeros(1, np.int64), np.array([7], np.int64),
        np.array([True]), np.array([cos_crit]), np.array([rho]), np.inf, 1e-6,
        0, 1e-12, 0.0, 100.0, first_r, first_e, first_k)
    return first_r[0], first_e[0], len(out[0])


def test_sonar_incidence_exactly_at_the_critical_angle_returns_rho():
    """psi <= critical returns rho (Webots' sonar rule, docs/sensors): at psi == critical the
    echo is heard at the hit's range and the ray is not mirrored on.
    Kills: ``c >= cc`` -> ``c > cc`` in the specular echo of kernels.echo_phase."""
    r, entity, mirrored = _one_specular_hit(cos_crit=0.6)
    assert (r, entity, mirrored) == (2.0, 7, 0)


def test_sonar_incidence_just_past_the_critical_angle_is_mirrored():
    """The other side of the same boundary: psi one ulp past critical gives no echo and one
    mirrored ray (so the boundary test above is not passing for a reason that ignores psi)."""
    r, entity, mirrored = _one_specular_hit(cos_crit=np.nextafter(0.6, 1.0))
    assert (r, entity, mirrored) == (np.inf, -1, 1)


# ---------------------------------------------------------------- the NIS gate
@pytest.mark.parametrize("dof", [1, 2, 3])
def test_nis_exactly_at_the_threshold_is_accepted(dof):
    """The gate accepts an NIS *at most* the quantile (book Sec 12.7.1): the value equal to the
    threshold passes, the next float above fails.  For dof 2 the chi-square quantile has the
    closed form -2 ln(1 - p), checked first so the threshold is the right number.
    Kills: ``value <= threshold`` -> ``value < threshold`` in NISGate.check."""
    gate = NISGate(0.99)
    thr = gate.threshold(dof)
    assert chi2_quantile(0.99, dof) == thr        # the cached threshold is the quantile
    closed = {1: 6.634896601021214, 2: -2.0 * math.log(0.01), 3: 11.344866730144373}[dof]
    assert thr == pytest.approx(closed, rel=1e-12)
    assert gate.check("s", thr, dof) is True
    assert gate.check("s", float(np.nextafter(thr, np.inf)), dof) is False
    assert gate.counts() == {"s": {"accepted": 1, "rejected": 1}}


# ---------------------------------------------------------------- encoders: floor, not round
def test_encoder_count_is_the_floor_of_turns_times_cpr_plus_the_disk_phase():
    """The count is floor(turns CPR + phase) with the disk phase in [0, 1): at the start (no
    rotation) every encoder reads 0 whatever its phase, and after turning a fraction f of one
    count it reads 0 or 1 - never -1 and never 2.  Rounding would read 1 at rest for every
    phase above 1/2 (half of these 32 seeds).
    Kills: ``np.floor(turns * cpr + disk)`` -> ``np.round(...)`` in WheelEncoders._measure."""
    cpr = 2000
    step = 2 * math.pi / cpr
    for seed in range(32):
        enc = sensor({"type": "wheel_encoders", "lines_per_rev": 500})
        g = np.random.default_rng(seed)
        enc.reset(g)
        m0 = enc.measure(truth(wheel_angles=[0.0, 0.0], rob=robot()), None, g)
        assert m0.value == [0, 0], seed
        m1 = enc.measure(truth(t=0.02, wheel_angles=[0.3 * step, -0.3 * step], rob=robot()), None, g)
        assert m1.value[0] in (0, 1) and m1.value[1] in (-1, 0), seed


# ---------------------------------------------------------------- pinhole: default principal point
def _optical_axis_pixel(cam) -> np.ndarray:
    uv, ok = cam.project(np.array([[3.0, 0.0, 0.0]]))     # straight ahead (sensor x)
    assert ok[0]
    return uv[0]


@pytest.mark.parametrize("w,h", [(64, 48), (65, 49)])
def test_pinhole_default_principal_point_is_the_image_centre(w, h):
    """Pixel centres sit at integer (u, v), so the centre of a W x H image is ((W-1)/2, (H-1)/2):
    the optical axis lands there, and the rays of pixels u and W-1-u are mirror images.
    Kills: the default cx = (W-1)/2 -> W/2 (and cy likewise), both in PinholeCamera.from_focal
    and in the sensor file's build (cameras/sensor.py build_pinhole)."""
    centre = np.array([(w - 1) / 2.0, (h - 1) / 2.0])
    cams = [PinholeCamera.from_focal(0.004, 1e-5, w, h),
            sensor({"type": "pinhole_camera", "fx": 80.0, "width": w, "height": h}).camera]
    for cam in cams:
        assert np.abs(_optical_axis_pixel(cam) - centre).max() < 1e-12
        _, d, _ = cam.rays(np.array([0.0, w - 1.0]), np.array([0.0, h - 1.0]))
        # pixel (0, 0) and (W-1, H-1): opposite corners, mirror images in y (left) and z (up)
        assert d[0] == pytest.approx(d[1] * np.array([1.0, -1.0, -1.0]), abs=1e-12)


def test_pinhole_given_principal_point_is_kept():
    """The other branch of the default: a given (cx, cy) is used as is."""
    cam = sensor({"type": "pinhole_camera", "fx": 80.0, "width": 64, "height": 48, "cx": 30.0, "cy": 20.0}).camera
    assert np.abs(_optical_axis_pixel(cam) - [30.0, 20.0]).max() < 1e-12


def test_gate_probability_bounds_and_the_open_gate():
    """probability in (0, 1]: 0 and anything above 1 are refused; 1.0 and None leave the gate open
    (an infinite threshold) but still count; a non-finite NIS never passes."""
    for bad in (0.0, -0.1, 1.0000001):
        with pytest.raises(ValueError, match="probability"):
            NISGate(bad)
    for open_gate in (NISGate(1.0), NISGate(None)):
        assert open_gate.threshold(2) == math.inf
        assert open_gate.check("a", 1e300, 2) is True
        assert open_gate.check("a", float("nan"), 2) is False
        assert open_gate.check("a", math.inf, 2) is False
        assert open_gate.counts() == {"a": {"accepted": 1, "rejected": 2}}
    gate = NISGate(0.5)          # the median of chi-square(2) is 2 ln 2
    assert gate.threshold(2) == pytest.approx(2 * math.log(2), rel=1e-12)
    assert chi2_quantile(0.5, 2) == pytest.approx(2 * math.log(2), rel=1e-12)   # uncached
    gate.check("b", 0.1, 2)
    gate.check("a", 5.0, 2)
    assert list(gate.counts()) == ["a", "b"]
    assert gate.counts()["b"] == {"accepted": 1, "rejected": 0}


def test_nis_is_the_quadratic_form_of_the_inverse_covariance():
    """z~^T S^-1 z~ against the explicit inverse, for a vector and for a scalar innovation."""
    from wmr_sense.estimators.gating import nis

    S = np.array([[2.0, 0.3], [0.3, 0.5]])
    nu = np.array([0.4, -0.7])
    assert nis(nu, S) == pytest.approx(float(nu @ np.linalg.inv(S) @ nu), rel=1e-12)
    assert nis(0.5, 0.25) == pytest.approx(1.0, rel=1e-15)


def test_gate_defaults_and_counts_of_a_sensor_never_accepted():
    """The default gate is at 0.99; a sensor with only rejections counts 0 accepted (and the
    reverse). Kills: the default probability and the zero defaults of NISGate.counts changed."""
    gate = NISGate()
    assert gate.threshold(2) == pytest.approx(-2.0 * math.log(0.01), rel=1e-12)
    gate.check("never", 1e9, 2)
    gate.check("always", 0.0, 2)
    assert gate.counts() == {"always": {"accepted": 1, "rejected": 0}, "never": {"accepted": 0, "rejected": 1}}


def test_is_spd_refuses_non_finite_and_indefinite_matrices():
    from wmr_sense.estimators.kalman import is_spd

    assert is_spd(np.eye(2)) and not is_spd(np.array([[1.0, 2.0], [2.0, 1.0]]))
    assert not is_spd(np.array([[np.nan, 0.0], [0.0, 1.0]])) and not is_spd(np.diag([np.inf, 1.0]))
