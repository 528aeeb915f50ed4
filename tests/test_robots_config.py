"""Robot files: every shipped file loads; every bad input is a ConfigError naming file and field."""
from __future__ import annotations

import copy
import math
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wmr_sense.config import PROJECT_ROOT, load_yaml
from wmr_sense.errors import ConfigError
from wmr_sense.robots import ROBOT_TYPES, RobotModel, load_robot

ROBOT_FILES = sorted((PROJECT_ROOT / "robots").glob("*.yaml"))
BASE = {p.name: load_yaml(p) for p in ROBOT_FILES}


def test_every_robot_file_loads_and_every_type_is_shipped():
    models = [load_robot(str(p)) for p in ROBOT_FILES]
    assert {m.name for m in models} >= {"diff_drive", "car_rear", "car_front", "tricycle", "omni3", "mecanum"}
    pioneer = load_robot("robots/pioneer.yaml")
    assert (pioneer.wheel_radius, pioneer.half_track) == (0.0975, 0.165)
    assert (pioneer.footprint.shape, pioneer.footprint.length_m, pioneer.footprint.width_m) == ("box", 0.455, 0.381)
    assert load_robot("robots/car.yaml").limits.steer_angle == pytest.approx(math.radians(35))


def _error(data, **kw) -> ConfigError:
    with pytest.raises(ConfigError) as info:
        load_robot(data, **kw)
    return info.value


def test_unknown_model_lists_allowed_types():
    err = _error({**BASE["pioneer.yaml"], "model": "hovercraft"}, file="scen.yaml", prefix="robot")
    assert (err.file, err.field) == ("scen.yaml", "robot.model")
    assert all(name in err.message for name in ROBOT_TYPES)


@pytest.mark.parametrize("section,key,value,field", [
    ("geometry", "wheel_radius_m", 0.0, "geometry.wheel_radius_m"),
    ("geometry", "half_track_m", -0.1, "geometry.half_track_m"),
    ("footprint", "radius_m", 0.2, "footprint"),  # a box with a radius
    ("limits", "steer_angle_deg", 30, "limits.steer_angle_deg"),  # no steering on a diff drive
    ("limits", "wheel_speed_rad_s", float("inf"), "limits.wheel_speed_rad_s"),
])
def test_bad_values_name_the_field(section, key, value, field):
    data = copy.deepcopy(BASE["pioneer.yaml"])
    data[section][key] = value
    err = _error(data, file="x.yaml")
    assert (err.file, err.field) == ("x.yaml", field)


def test_omni_custom_layout_needs_distinct_directions():
    data = copy.deepcopy(BASE["omni3.yaml"])
    data["geometry"].update(layout="custom")
    assert _error(data).field == "geometry"
    data["geometry"]["drive_directions_deg"] = [0, 0, 240]
    assert "distinct" in _error(data).message
    data["geometry"]["drive_directions_deg"] = [60, 180, 300]
    assert isinstance(load_robot(data), RobotModel)


def test_path_resolved_against_the_referring_file(tmp_path: Path):
    (tmp_path / "my.yaml").write_text("model: diff_drive\ngeometry: {wheel_radius_m: 0.1, half_track_m: 0.2}\n"
                                      "footprint: {shape: circle, radius_m: 0.3, height_m: 0.2}\n")
    scenario = tmp_path / "scenario.yaml"
    assert load_robot("my.yaml", file=str(scenario)).wheel_radius == 0.1
    assert load_robot("robots/pioneer.yaml", file=str(scenario)).name == "diff_drive"  # project root
    err = _error("nope.yaml", file=str(scenario), prefix="robot")
    assert (err.file, err.field) == (str(scenario), "robot")
    assert _error(42, file="s.yaml", prefix="robot").field == "robot"


JUNK = st.one_of(st.none(), st.booleans(), st.integers(-10, 10), st.floats(allow_nan=True, allow_infinity=True),
                 st.text(max_size=8), st.lists(st.floats(-400, 400), max_size=4),
                 st.dictionaries(st.text(max_size=5), st.integers(), max_size=2),
                 st.sampled_from(list(ROBOT_TYPES) + ["book", "watanabe", "custom", "circle", "box"]))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(sorted(BASE)), st.data())
def test_mutated_robot_files_give_a_model_or_a_config_error(name, data):
    doc = copy.deepcopy(BASE[name])
    for _ in range(data.draw(st.integers(1, 4))):
        target = doc
        section = data.draw(st.sampled_from(sorted(doc) + ["<top>"]))
        if section != "<top>" and isinstance(doc.get(section), dict):
            target = doc[section]
        keys = sorted(map(str, target)) + ["layout", "drive_directions_deg", "steer_angle_deg", "bogus"]
        key = data.draw(st.sampled_from(keys))
        if data.draw(st.booleans()):
            target.pop(key, None)
        else:
            target[key] = data.draw(JUNK)
    try:
        result = load_robot(doc, file="fuzz.yaml")
    except ConfigError as err:
        assert err.file == "fuzz.yaml"
    else:
        assert isinstance(result, RobotModel)
