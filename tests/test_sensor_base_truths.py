"""The sensor contract (sensors/base.py, sensors/loader.py) against independent truths.

Closed forms written out with math (frames, lever arms, range and bearing), central differences
for every Jacobian, the documented rules at their boundaries (failure windows [start, end), the
finite-row test, NaN-to-null in JSON) and the loader's merge and override rules.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from sensor_helpers import sensor, truth
from wmr_sense.errors import ConfigError
from wmr_sense.sensors.base import (FailureWindow, Measurement, MeasurementModel, MountSpec, Observation,
                                    PlanarMount, RangeBearingModel, RayRequest, RaySensor, Sensor, StackedModel,
                                    SubsetModel, register_sensor, usable_rows)
from wmr_sense.sensors.loader import MountEntry, _merge, mounted_sensor


def pose_tf(x, y, phi):
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[c, -s, 0, x], [s, c, 0, y], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def test_body_frame_and_sensor_frame_by_hand():
    tr = truth(pose=(1.0, -2.0, 0.7))
    np.testing.assert_allclose(tr.body_tf(), pose_tf(1.0, -2.0, 0.7), atol=1e-15)
    s = sensor({"type": "gps"}, mount=MountSpec(xyz=(0.3, 0.1, 0.5), rpy_deg=(0, 0, 90)))
    want = pose_tf(1.0, -2.0, 0.7) @ np.array([[0, -1, 0, 0.3], [1, 0, 0, 0.1], [0, 0, 1, 0.5], [0, 0, 0, 1.0]])
    np.testing.assert_allclose(s.sensor_tf(tr), want, atol=1e-12)
    tr.state[:3] = (5.0, 0.0, 0.0)                   # the same truth moved in place: a new frame
    np.testing.assert_allclose(s.sensor_tf(tr)[:3, 3], [5.3, 0.1, 0.5], atol=1e-12)
    assert tr.pose.tolist() == [5.0, 0.0, 0.0]


def test_measurement_json_keeps_integers_and_nulls_non_finite_numbers():
    m = Measurement("s", 2, np.array([[1.5, np.nan], [np.inf, -2.0]]), 1, "m")
    assert m.as_json() == {"time_s": 2.0, "valid": True, "value": [[1.5, None], [None, -2.0]], "unit": "m"}
    assert type(m.as_json()["time_s"]) is float and m.as_json()["valid"] is True
    ints = Measurement("s", 0.0, np.array([3, 4]), False, "ticks").as_json()
    assert ints["value"] == [3, 4] and all(type(v) is int for v in ints["value"]) and ints["valid"] is False
    assert Measurement("s", 0.0, float("nan"), False, "m").as_json()["value"] is None
    assert Measurement("s", 0.0, 0.25, True, "m").as_json()["value"] == 0.25
    json.dumps(m.as_json(), allow_nan=False)


class Polar(MeasurementModel):
    """z = (|p|, atan2(p_y, p_x) + phi), the second row an angle: the defaults only."""

    dim = 2
    angular = (False, True)

    def h(self, x):
        return np.array([math.hypot(x[0], x[1]), math.atan2(x[1], x[0]) + x[2]])

    def R(self, x=None):
        return np.diag([0.04, 0.01])


def test_default_jacobian_is_the_analytic_one_across_the_angle_wrap():
    """Central differences through the wrapping residual: right even where h jumps by 2 pi."""
    x = np.array([-3.0, 1e-8, 0.2])                # atan2 sits on its +-pi cut
    r2 = x[0] ** 2 + x[1] ** 2
    want = np.array([[x[0] / math.sqrt(r2), x[1] / math.sqrt(r2), 0.0], [-x[1] / r2, x[0] / r2, 1.0]])
    np.testing.assert_allclose(Polar().H(x), want, atol=1e-6)
    np.testing.assert_allclose(Polar().H([3, 4, 0]), [[0.6, 0.8, 0], [-0.16, 0.12, 1]], atol=1e-8)


def test_default_residual_wraps_angular_rows_only_and_valid_is_finite():
    m = Polar()
    np.testing.assert_allclose(m.residual([7.0, 3.1], [0.5, -3.1]), [6.5, 6.2 - 2 * math.pi], atol=1e-12)
    np.testing.assert_allclose(m.residual([1, 3], [0, -3]), [1.0, 6 - 2 * math.pi], atol=1e-12)
    assert m.valid([1.0, np.nan]).tolist() == [True, False]
    assert m.valid([np.inf, 2]).tolist() == [False, True]


class Growing(Polar):
    """R(x) grows with |x|: a state-dependent noise."""

    def R(self, x=None):
        return np.diag([0.04, 0.01]) * (1.0 if x is None else 1.0 + float(np.hypot(x[0], x[1])))


def test_a_subset_takes_the_state_dependent_noise_at_x():
    np.testing.assert_allclose(SubsetModel(Growing(), [1]).R(np.array([3.0, 4.0, 0.0])), [[0.06]])
    np.testing.assert_allclose(SubsetModel(Growing(), [0]).R(), [[0.04]])


def test_subset_and_stacked_models_by_their_rows_and_blocks():
    p = Polar()
    x = np.array([3.0, 4.0, 0.1])
    sub = SubsetModel(p, [1])
    assert sub.dim == 1 and sub.angular == (True,)
    np.testing.assert_allclose(sub.h(x), p.h(x)[1:])
    np.testing.assert_allclose(sub.H(x), p.H(x)[1:])
    np.testing.assert_array_equal(sub.R(), [[0.01]])
    np.testing.assert_allclose(sub.residual([3.1], [-3.1]), [6.2 - 2 * math.pi])
    st = StackedModel([p, sub, SubsetModel(p, [0])])
    assert st.dim == 4 and st.angular == (False, True, True, False)
    np.testing.assert_allclose(st.h(x), np.r_[p.h(x), p.h(x)[1], p.h(x)[0]])
    np.testing.assert_allclose(st.H(x), np.vstack([p.H(x), p.H(x)[1:], p.H(x)[:1]]))
    np.testing.assert_array_equal(st.R(), np.diag([0.04, 0.01, 0.01, 0.04]))
    np.testing.assert_allclose(st.residual([1, 3.1, 3.1, 3.1], [0, -3.1, -3.1, -3.1]),
                               [1, 6.2 - 2 * math.pi, 6.2 - 2 * math.pi, 6.2], atol=1e-12)
    obs = Observation([(np.array([5.0, 1.0]), p), (np.array([[0.9]]), sub)])
    np.testing.assert_array_equal(obs.z, [5.0, 1.0, 0.9])
    assert obs.model.dim == 3 and Observation([(np.zeros(2), p)]).model is p


def test_usable_rows_drops_exactly_the_non_finite_rows():
    p = Polar()
    model, z = usable_rows(p, np.array([[2.0], [1.0]]))
    assert model is p and z.tolist() == [2.0, 1.0]
    model, z = usable_rows(p, [np.nan, 1.0])
    assert isinstance(model, SubsetModel) and model.rows.tolist() == [1] and z.tolist() == [1.0]
    assert model.angular == (True,)
    model, z = usable_rows(p, [np.nan, np.inf])
    assert model.dim == 0 and z.size == 0


def test_planar_mount_from_a_transform_and_its_lever_by_hand():
    tf = MountSpec(xyz=(0.4, -0.2, 0.3), rpy_deg=(0, 0, 30)).transform()
    pm = PlanarMount.of(tf)
    assert pm.xy == pytest.approx((0.4, -0.2), abs=1e-15) and pm.yaw == pytest.approx(math.radians(30), abs=1e-12)
    assert MountSpec(xyz=(0.4, -0.2, 0.3), rpy_deg=(0, 0, -150)).planar().yaw == pytest.approx(math.radians(-150))
    phi = 2.0
    c, s = math.cos(phi), math.sin(phi)
    np.testing.assert_allclose(pm.lever(phi), [0.4 * c + 0.2 * s, 0.4 * s - 0.2 * c], atol=1e-15)
    h = 1e-6
    np.testing.assert_allclose(pm.dlever_dphi(phi), (pm.lever(phi + h) - pm.lever(phi - h)) / (2 * h), atol=1e-9)
    np.testing.assert_allclose(pm.origin(np.array([1, 2, phi, 9.0])), [1 + 0.4 * c + 0.2 * s, 2 + 0.4 * s - 0.2 * c])
    np.testing.assert_allclose(pm.origin([1, 2, 0]), [1.4, 1.8])


def test_range_bearing_by_hand_and_its_jacobians_by_differences():
    """A sensor at lever (0.3, 0.2) yawed 0.4 rad sees the landmark (4, 3) from pose (1, -1, 0.5):
    range and bearing written out; H (pose and, in SLAM, landmark columns) by central differences."""
    m = RangeBearingModel((4.0, 3.0), (0.3, 0.2), 0.4, 0.1, 0.02)
    x = np.array([1.0, -1.0, 0.5])
    c, s = math.cos(0.5), math.sin(0.5)
    ox, oy = 1 + 0.3 * c - 0.2 * s, -1 + 0.3 * s + 0.2 * c
    want = [math.hypot(4 - ox, 3 - oy), math.remainder(math.atan2(3 - oy, 4 - ox) - 0.5 - 0.4, 2 * math.pi)]
    np.testing.assert_allclose(m.h(x), want, atol=1e-12)
    np.testing.assert_allclose(m.R(), np.diag([0.01, 0.0004]), rtol=1e-15, atol=0)
    m.R()[0, 0] = 5
    assert m.R()[0, 0] == pytest.approx(0.01)
    slam = m.in_state(3)
    xs = np.array([1.0, -1.0, 0.5, 4.0, 3.0, 7.0])
    np.testing.assert_allclose(slam.h(xs), want, atol=1e-12)
    for model, state in ((m, x), (slam, xs)):
        fd = MeasurementModel.H(model, state)
        np.testing.assert_allclose(model.H(state), fd, atol=1e-7)
    assert slam.in_state(None).index is None and np.allclose(slam.in_state(None).h(x), want)
    with pytest.raises(ValueError, match="no landmark"):
        RangeBearingModel(None, (0, 0), 0, 1, 1).h(x)


class Probe(Sensor):
    type_name = ""
    unit = "u"
    calls = 0

    def _measure(self, truth, world, rng):
        return [float(rng.standard_normal()), 1.0], True, {"beam_valid": [True, False]}

    def measurement_model(self, world=None):
        Probe.calls += 1
        return None if world == "none" else Polar()


def test_failure_windows_are_half_open_and_noise_is_still_drawn():
    s = Probe("s", sensor({"type": "gps"}).spec, None, [FailureWindow(start_s=2.0, end_s=3.0)])
    assert [s.failed_at(t) for t in (1.999, 2.0, 2.5, 3.0)] == [False, True, True, False]
    m = s._stamp(truth(t=2.0), [1.0, 2.0], True, {"k": 1})
    assert not m.valid and np.isnan(m.value).all() and np.shape(m.value) == (2,)
    assert m.extra == {"k": 1, "failure": True}
    scalar = s._stamp(truth(t=2.5), 4.0, True, {})
    assert isinstance(scalar.value, float) and math.isnan(scalar.value)
    ok = s._stamp(truth(t=3.0), [1.0, 2.0], 1, {"k": 1})
    assert ok.valid is True and ok.value == [1.0, 2.0] and ok.extra == {"k": 1} and ok.time_s == 3.0
    assert ok.sensor == "s" and ok.unit == "u"


def test_reading_vector_and_observe_build_the_model_once_per_world():
    base = sensor({"type": "gps"})
    p = Probe("p", base.spec, None, None)
    m = p.measure(truth(t=0.0), None, np.random.default_rng(0))
    z = p.reading_vector(m)
    assert np.isnan(z[1]) and z[0] == m.value[0] and m.value[1] == 1.0        # a copy, not the value
    m.extra["beam_valid"] = [False]                                           # wrong size: ignored
    assert not np.isnan(p.reading_vector(m)).any()
    m.extra = None
    assert p.reading_vector(m).tolist() == m.value
    Probe.calls = 0
    w1, w2 = object(), object()
    o1, o2 = p.observe(m, w1), p.observe(m, w1)
    assert Probe.calls == 1 and o1.parts[0][1] is o2.parts[0][1]
    p.observe(m, w2)
    p.observe(m, None)
    p.observe(m, None)
    assert Probe.calls == 4
    assert p.observe(m, "none") is None


def test_assuming_replaces_fields_and_the_mount_and_drops_failures():
    s = sensor({"type": "gps", "uere_sigma_m": 3.0, "rate_hz": 2.0}, mount=MountSpec(xyz=(0.1, 0.2, 0.5)),
               failures=[FailureWindow(start_s=0.0, end_s=9.0)])
    assert s.assuming(None) is s and s.assuming({}) is s
    a = s.assuming({"uere_sigma_m": 1.0, "mount": {"rpy_deg": [0, 0, 90]}})
    assert type(a) is type(s) and a.name == s.name
    assert a.spec.uere_sigma_m == 1.0 and a.spec.rate_hz == 2.0 and s.spec.uere_sigma_m == 3.0
    assert a.mount.xyz == (0.1, 0.2, 0.5) and a.mount.rpy_deg == (0, 0, 90) and a.failures == []
    b = s.assuming({"uere_sigma_m": 2.0})
    assert b.mount is s.mount
    with pytest.raises(ConfigError) as e:
        s.assuming({"uere_sigma_m": -1.0}, "f.yaml", "est.assumed")
    assert "f.yaml" in str(e.value) and "est.assumed.uere_sigma_m" in str(e.value)
    with pytest.raises(ConfigError) as e:
        s.assuming({"mount": {"xyz": "up"}}, "f.yaml", "est.assumed")
    assert str(e.value).startswith("f.yaml:est.assumed.mount.xyz")


class Beam(RaySensor):
    """One ray from the truth's position along its heading; the reading uses everything it is handed."""

    unit = "m"

    def ray_request(self, truth, rng):
        x, y, phi = truth.pose
        return RayRequest(np.array([[x, y, 0.5]]), np.array([[math.cos(phi), math.sin(phi), 0.0]]), 7.0,
                          {"id": 3})

    def from_hits(self, request, hits, truth, world, rng):
        return [float(hits), request.data["id"], truth.t, world.tag, float(rng.random())], True, {}


class FakeWorld:
    tag = 11.0

    def cast(self, origins, directions, max_range):
        return float(origins[0, 0] + 10 * directions[0, 1] + 100 * max_range)


def test_ray_sensor_casts_its_request_and_finish_applies_failures():
    base = sensor({"type": "gps"})
    b = Beam("b", base.spec, None, [FailureWindow(start_s=1.0, end_s=2.0)])
    w = FakeWorld()
    tr = truth(pose=(2.0, 0.0, math.pi / 2), t=0.25)
    m = b.measure(tr, w, np.random.default_rng(0))
    want = [2.0 + 10.0 + 700.0, 3, 0.25, 11.0, float(np.random.default_rng(0).random())]
    assert m.value == pytest.approx(want) and m.valid is True
    req = b.ray_request(tr, None)
    fin = b.finish(req, 5.0, tr, w, np.random.default_rng(0))
    assert fin.value == pytest.approx([5.0, 3, 0.25, 11.0, want[-1]]) and fin.valid is True
    failed = b.finish(req, 5.0, truth(t=1.5), w, np.random.default_rng(0))
    assert not failed.valid and np.isnan(failed.value).all()
    assert b.reading_points(m, tr) is None


def test_register_sensor_needs_a_type_name():
    with pytest.raises(TypeError, match="Probe has no type_name"):
        register_sensor(Probe)


def test_merge_is_deep_and_the_override_wins():
    base = {"a": 1, "noise": {"sigma": 1.0, "tau": 5.0}, "l": [1]}
    out = _merge(base, {"noise": {"sigma": 2.0}, "l": [2], "b": {"c": 1}})
    assert out == {"a": 1, "noise": {"sigma": 2.0, "tau": 5.0}, "l": [2], "b": {"c": 1}}
    assert base["noise"] == {"sigma": 1.0, "tau": 5.0}
    assert _merge({"a": 1}, {"a": {"x": 1}}) == {"a": {"x": 1}}


def test_mounted_sensor_rules():
    inline = {"type": "gps", "uere_sigma_m": 3.0}
    s = mounted_sensor("g", MountEntry(inline=inline, rate_hz=5.0, latency_s=0.2, overrides={"uere_sigma_m": 1.0},
                                       mount=MountSpec(xyz=(0.1, 0, 0.5))), "sc.yaml")
    assert (s.name, s.spec.rate_hz, s.spec.latency_s, s.spec.uere_sigma_m) == ("g", 5.0, 0.2, 1.0)
    assert s.mount.xyz == (0.1, 0, 0.5)
    kept = mounted_sensor("g", MountEntry(inline={**inline, "rate_hz": 3.0, "latency_s": 0.1}), "sc.yaml")
    assert (kept.spec.rate_hz, kept.spec.latency_s) == (3.0, 0.1)
    for bad in (MountEntry(), MountEntry(spec="sensors/gps_standalone.yaml", inline=inline)):
        with pytest.raises(ConfigError, match="exactly one of"):
            mounted_sensor("g", bad, "sc.yaml")
    with pytest.raises(ConfigError) as e:
        mounted_sensor("g", MountEntry(inline={**inline, "uere_sigma_m": -1}), "sc.yaml")
    assert "sc.yaml" in str(e.value) and "sensors.g.inline.uere_sigma_m" in str(e.value)
    f = MountEntry(spec="sensors/gps_standalone.yaml", failures=[FailureWindow(start_s=1, end_s=2)])
    fs = mounted_sensor("g", f, "scenarios/x.yaml")
    assert fs.spec.uere_sigma_m == 3.0 and fs.failed_at(1.5)
    with pytest.raises(ConfigError) as e:
        mounted_sensor("g", MountEntry(spec="sensors/gps_standalone.yaml", overrides={"uere_sigma_m": -1}),
                       "scenarios/x.yaml")
    assert "scenarios/x.yaml" in str(e.value) and "sensors.g.overrides.uere_sigma_m" in str(e.value)


def test_sensor_files_are_named_by_their_stem_and_errors_name_file_and_field(tmp_path):
    from wmr_sense.sensors.loader import load_sensor_file, sensor_from_dict
    s = load_sensor_file("sensors/gps_standalone.yaml")
    assert s.name == "gps_standalone" and s.mount.xyz == (0.0, 0.0, 0.0) and s.failures == []
    assert load_sensor_file("sensors/gps_standalone.yaml", "rx").name == "rx"
    bad = tmp_path / "bad.yaml"
    bad.write_text("type: gps\nuere_sigma_m: -3\n")
    with pytest.raises(ConfigError) as e:
        load_sensor_file(bad)
    assert str(e.value).startswith(f"{bad}:uere_sigma_m:")
    with pytest.raises(ConfigError) as e:
        sensor_from_dict("x", {"type": "no_such_device"}, "sc.yaml", "sensors.x")
    assert "sc.yaml" in str(e.value) and "sensors.x.type" in str(e.value) and "unknown sensor type" in str(e.value)
    with pytest.raises(ConfigError) as e:
        sensor_from_dict("x", {"type": "no_such_device"}, "f.yaml", "")
    assert str(e.value).startswith("f.yaml:type:")
    w = [FailureWindow(start_s=0.0, end_s=1.0)]
    s = sensor_from_dict("x", {"type": "gps"}, "f.yaml", "", MountSpec(xyz=(1, 2, 3)), w)
    assert s.mount.xyz == (1, 2, 3) and s.failed_at(0.5)


def test_a_truth_with_more_state_than_the_pose_and_a_spatial_landmark():
    tr = truth(state=(1.0, -2.0, 0.7, 0.3, 0.1))          # a dynamic plant's state: pose, then speeds
    np.testing.assert_allclose(tr.body_tf(), pose_tf(1.0, -2.0, 0.7), atol=1e-15)
    flat = RangeBearingModel((4.0, 3.0), (0.3, 0.2), 0.4, 0.1, 0.02)
    high = RangeBearingModel((4.0, 3.0, 2.5), (0.3, 0.2), 0.4, 0.1, 0.02)   # a landmark given with its height
    x = np.array([1.0, -1.0, 0.5])
    np.testing.assert_array_equal(high.h(x), flat.h(x))


def test_no_usable_row_leaves_an_empty_model():
    model, z = usable_rows(Polar(), [np.nan, np.nan])
    x = np.array([3.0, 4.0, 0.0])
    assert model.h(x).shape == (0,) and model.H(x).shape == (0, 3) and model.R().shape == (0, 0)


def test_stacked_noise_is_taken_at_x():
    st = StackedModel([Growing(), SubsetModel(Growing(), [1])])
    np.testing.assert_allclose(np.diag(st.R(np.array([3.0, 4.0, 0.0]))), [0.24, 0.06, 0.06])


def test_an_integer_reading_with_flagged_beams():
    base = sensor({"type": "gps"})
    p = Probe("p", base.spec, None, None)
    m = Measurement("p", 0.0, [3, 4, 5], True, "ticks", {"beam_valid": [True, False, True]})
    z = p.reading_vector(m)
    assert z.dtype == float and z[0] == 3.0 and np.isnan(z[1]) and z[2] == 5.0


def test_registered_types_are_found_by_name():
    from wmr_sense.sensors.base import SENSOR_TYPES

    class Registered(Probe):
        type_name = "h20_registered_probe"

    try:
        assert register_sensor(Registered) is Registered and SENSOR_TYPES.lookup("h20_registered_probe") is Registered
    finally:
        SENSOR_TYPES.pop("h20_registered_probe", None)


def test_mounted_sensor_errors_name_the_right_file_and_field(tmp_path):
    with pytest.raises(ConfigError) as e:
        mounted_sensor("g", MountEntry(), "sc.yaml")
    assert str(e.value).startswith("sc.yaml:sensors.g:")
    with pytest.raises(ConfigError) as e:
        mounted_sensor("g", MountEntry(spec="no_such_sensor.yaml"), "sc.yaml")
    assert str(e.value).startswith("sc.yaml:sensors.g.spec:") and "sensor file" in str(e.value)
    dev = tmp_path / "dev.yaml"
    dev.write_text("type: gps\nuere_sigma_m: -1\n")
    with pytest.raises(ConfigError) as e:                 # a bad value in the sensor file: that file, its field
        mounted_sensor("g", MountEntry(spec=str(dev)), str(tmp_path / "sc.yaml"))
    assert str(e.value).startswith(f"{dev}:uere_sigma_m:")
    with pytest.raises(ConfigError) as e:                 # a bad inline value without overrides: the inline field
        mounted_sensor("g", MountEntry(inline={"type": "gps", "uere_sigma_m": -1}), "sc.yaml")
    assert str(e.value).startswith("sc.yaml:sensors.g.inline.uere_sigma_m:")


def test_subset_rows_may_be_any_sequence_of_integers_even_none():
    p = Polar()
    x = np.array([3.0, 4.0, 0.1])
    none = SubsetModel(p, [])
    assert none.dim == 0 and none.angular == () and none.h(x).shape == (0,) and none.R().shape == (0, 0)
    swapped = SubsetModel(p, (1, 0))
    np.testing.assert_allclose(swapped.h(x), p.h(x)[::-1])
    np.testing.assert_array_equal(swapped.R(), np.diag([0.01, 0.04]))
    assert swapped.angular == (True, False)
