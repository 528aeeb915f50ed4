"""geometry, rng and config helpers against closed forms and their own definitions."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wmr_sense.config import StrictModel, PositiveFloat, load_yaml, parse
from wmr_sense.errors import ConfigError
from wmr_sense.geometry import rot_rpy, se2_compose, se2_relative, se3, transform_points, wrap_angle
from wmr_sense.rng import RngFactory, component_rng

angles = st.floats(-50.0, 50.0, allow_nan=False)


@given(angles)
def test_wrap_angle_range_and_equivalence(a):
    w = float(wrap_angle(a))
    assert -np.pi <= w < np.pi
    assert np.isclose(np.cos(w), np.cos(a)) and np.isclose(np.sin(w), np.sin(a))


@settings(max_examples=50)
@given(st.tuples(angles, angles, angles), st.tuples(angles, angles, angles))
def test_se2_relative_inverts_compose(a, b):
    a = np.array([a[0], a[1], float(wrap_angle(a[2]))])
    b = np.array(b)
    c = se2_compose(a, b)
    back = se2_relative(a, c)
    assert np.allclose(back[:2], b[:2], atol=1e-9)
    assert np.isclose(float(wrap_angle(back[2] - b[2])), 0.0, atol=1e-9)


def test_rot_rpy_is_rotation_and_yaw_is_ccw():
    r = rot_rpy(0.3, -0.2, 1.1)
    assert np.allclose(r @ r.T, np.eye(3)) and np.isclose(np.linalg.det(r), 1.0)
    # yaw +90 deg turns body x (forward) into world y (left)
    t = se3((1.0, 2.0, 0.0), (0.0, 0.0, np.pi / 2))
    assert np.allclose(transform_points(t, [[1.0, 0.0, 0.0]]), [[1.0, 3.0, 0.0]])


def test_component_streams_are_reproducible_and_independent():
    a1 = component_rng(7, "sensor/gyro").standard_normal(5)
    a2 = component_rng(7, "sensor/gyro").standard_normal(5)
    b = component_rng(7, "sensor/compass").standard_normal(5)
    c = component_rng(8, "sensor/gyro").standard_normal(5)
    assert np.array_equal(a1, a2)
    assert not np.allclose(a1, b) and not np.allclose(a1, c)


def test_adding_a_component_does_not_change_another_stream():
    f1 = RngFactory(3)
    x1 = f1.get("sensor/gyro").standard_normal(4)
    f2 = RngFactory(3)
    f2.get("sensor/new_sonar").standard_normal(100)   # another component drawing first
    x2 = f2.get("sensor/gyro").standard_normal(4)
    assert np.array_equal(x1, x2)


class _Demo(StrictModel):
    radius_m: PositiveFloat
    items: list[PositiveFloat] = []


def test_parse_names_file_and_field():
    with pytest.raises(ConfigError) as e:
        parse(_Demo, {"radius_m": 1.0, "items": [1.0, -2.0]}, "demo.yaml")
    assert e.value.file == "demo.yaml" and e.value.field == "items[1]"
    with pytest.raises(ConfigError) as e:
        parse(_Demo, {"radius_m": 1.0, "colour": 3}, "demo.yaml")
    assert e.value.field == "colour" and "unknown key" in e.value.message
    with pytest.raises(ConfigError) as e:
        parse(_Demo, {"radius_m": float("nan")}, "demo.yaml")
    assert e.value.field == "radius_m"


def test_load_yaml_errors(tmp_path):
    with pytest.raises(ConfigError, match="file not found"):
        load_yaml(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("a: [1, 2\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_yaml(bad)
    lst = tmp_path / "list.yaml"
    lst.write_text("- 1\n- 2\n")
    with pytest.raises(ConfigError, match="mapping"):
        load_yaml(lst)


class _Scaled(StrictModel):
    scale: PositiveFloat | tuple[PositiveFloat, PositiveFloat] = 1.0
    table: dict[str, PositiveFloat] = {}


def test_field_paths_drop_pydantic_tags():
    with pytest.raises(ConfigError) as e:
        parse(_Scaled, {"scale": -1.0}, "f.yaml", prefix="meshes[0]")
    assert e.value.field == "meshes[0].scale"
    with pytest.raises(ConfigError) as e:
        parse(_Scaled, {"table": {"a": 1.0, "b": -2.0}}, "f.yaml")
    assert e.value.field == "table.b"


def test_field_paths_skip_discriminated_union_tags():
    from typing import Annotated, Literal, Union

    from pydantic import Field

    class White(StrictModel):
        type: Literal["white"]
        sigma: PositiveFloat

    class Bias(StrictModel):
        type: Literal["bias"]
        value: float

    class Chain(StrictModel):
        noise: list[Annotated[Union[White, Bias], Field(discriminator="type")]]

    with pytest.raises(ConfigError) as e:
        parse(Chain, {"noise": [{"type": "bias", "value": 1.0}, {"type": "white", "sigma": -1.0}]}, "n.yaml")
    assert e.value.field == "noise[1].sigma"


def test_measurement_json_keeps_integers_and_nulls_non_finite():
    from wmr_sense.sensors.base import Measurement

    assert Measurement("enc", 0.5, np.array([3, -2]), True, "tick").as_json() == {
        "time_s": 0.5, "valid": True, "value": [3, -2], "unit": "tick"}
    j = Measurement("l", 0.0, np.array([1.5, np.nan, np.inf]), True, "m").as_json()
    assert j["value"] == [1.5, None, None]
    assert Measurement("s", 0.0, float("nan"), False, "m").as_json()["value"] is None


def test_field_paths_skip_tags_of_any_discriminator_field():
    from typing import Annotated, Literal, Union

    from pydantic import Field

    class Para(StrictModel):
        shape: Literal["parabolic"]
        a_m: PositiveFloat

    class Sphere(StrictModel):
        shape: Literal["spherical"]
        radius_m: PositiveFloat

    class Cam(StrictModel):
        mirror: Annotated[Union[Para, Sphere], Field(discriminator="shape")]

    with pytest.raises(ConfigError) as e:
        parse(Cam, {"mirror": {"shape": "parabolic", "a_m": 0.0}}, "c.yaml")
    assert e.value.field == "mirror.a_m"
