"""Reference trajectories: derivatives against finite differences, twist against the path."""
from __future__ import annotations

import numpy as np
import pytest

from wmr_sense.control.references import make_reference
from wmr_sense.errors import ConfigError
from wmr_sense.geometry import wrap_angle

SPECS = [
    {"type": "line", "start": [1.0, 2.0], "heading_deg": 30.0, "speed_m_s": 0.4},
    {"type": "circle", "center": [0.0, 0.0], "radius_m": 2.0, "speed_m_s": 0.5, "phase_deg": 10.0},
    {"type": "circle", "center": [1.0, 0.0], "radius_m": 1.0, "speed_m_s": -0.3},
    {"type": "figure_eight", "center": [3.0, 1.0], "half_length_m": 3.0, "half_width_m": 1.5,
     "period_s": 40.0, "heading_deg": 20.0},
]


@pytest.mark.parametrize("spec", SPECS)
def test_derivatives_match_finite_differences(spec):
    ref = make_reference(spec, "<test>")
    h = 1e-4
    for t in np.linspace(0.3, 25.0, 9):
        p0, d0, dd0, _ = ref.derivatives(t)
        pp, dp, ddp, _ = ref.derivatives(t + h)
        pm, dm, ddm, _ = ref.derivatives(t - h)
        assert np.allclose((pp - pm) / (2 * h), d0, atol=1e-6)
        assert np.allclose((dp - dm) / (2 * h), dd0, atol=1e-6)
        s0, sp, sm = ref.sample(t), ref.sample(t + h), ref.sample(t - h)
        # (5.51): the heading rate is omega_d, the speed rate is v_d'
        assert np.isclose(float(wrap_angle(sp.pose[2] - sm.pose[2])) / (2 * h), s0.twist[1], atol=1e-5)
        assert np.isclose((sp.twist[0] - sm.twist[0]) / (2 * h), s0.accel[0], atol=1e-5)
        assert np.isclose((sp.twist[1] - sm.twist[1]) / (2 * h), s0.accel[1], atol=1e-4)
        # non-holonomic reference: x_d' sin phi_d = y_d' cos phi_d
        assert np.isclose(d0[0] * np.sin(s0.pose[2]), d0[1] * np.cos(s0.pose[2]), atol=1e-12)


def test_circle_closed_form():
    ref = make_reference({"type": "circle", "radius_m": 2.0, "speed_m_s": 0.5}, "<test>")
    s = ref.sample(3.0)
    assert np.isclose(s.twist[0], 0.5) and np.isclose(s.twist[1], 0.25)
    assert np.isclose(np.hypot(*s.pose[:2]), 2.0)


def test_goal_is_at_rest_with_its_heading():
    s = make_reference({"type": "goal", "pose": [1.0, -1.0, 90.0]}, "<test>").sample(5.0)
    assert np.allclose(s.pose, [1.0, -1.0, np.pi / 2]) and np.allclose(s.twist, 0.0)


def test_bad_reference_names_field():
    with pytest.raises(ConfigError) as e:
        make_reference({"type": "spiral"}, "s.yaml")
    assert e.value.field == "reference.type" and "allowed" in e.value.message
    with pytest.raises(ConfigError) as e:
        make_reference({"type": "circle", "radius_m": -1.0}, "s.yaml")
    assert e.value.field == "reference.radius_m"
