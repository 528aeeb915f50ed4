"""Scenario loading: overrides by dotted path, and mutated YAML never escapes as a crash."""
from __future__ import annotations

import copy

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wmr_sense.errors import ConfigError
from wmr_sense.sim.scenario import Scenario, load_scenario, set_dotted


def test_default_scenario_loads(root):
    sc = load_scenario(root / "scenarios/default.yaml")
    assert sc.world.name == "office" and sc.robot.name == "diff_drive"
    assert sc.base_ns == 10_000_000 and sc.controller_ticks == 5 and sc.n_ticks == 6000


def test_overrides_by_dotted_path(root):
    sc = load_scenario(root / "scenarios/default.yaml",
                       {"seed": 9, "controller.K_x": 2.5, "reference.period_s": 80.0})
    assert sc.spec.seed == 9 and sc.controller.spec.K_x == 2.5 and sc.reference.w == pytest.approx(2 * 3.14159265 / 80)


def test_sensor_field_overrides_go_to_the_device():
    data = {"sensors": {"gyro": {"spec": "x.yaml"}}}
    set_dotted(data, "sensors.gyro.noise.sigma", 0.1)
    set_dotted(data, "sensors.gyro.rate_hz", 50)
    assert data["sensors"]["gyro"] == {"spec": "x.yaml", "overrides": {"noise": {"sigma": 0.1}}, "rate_hz": 50}
    with pytest.raises(ConfigError, match="no such entry 'sensors.sonar'"):
        set_dotted(data, "sensors.sonar.noise.sigma", 0.1)


JUNK = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True),
                 st.text(max_size=8), st.lists(st.integers(-3, 3), max_size=4),
                 st.dictionaries(st.text(max_size=5), st.integers(), max_size=2))


def _paths(d, prefix=()):
    for k, v in d.items():
        yield prefix + (k,)
        if isinstance(v, dict):
            yield from _paths(v, prefix + (k,))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_mutated_scenarios_load_or_raise_config_error(data, default_scenario_data, write_scenario):
    d = copy.deepcopy(default_scenario_data)
    paths = list(_paths(d))
    for _ in range(data.draw(st.integers(1, 3))):
        path = data.draw(st.sampled_from(paths))
        node = d
        for k in path[:-1]:
            node = node.get(k) if isinstance(node, dict) else None
        if not isinstance(node, dict):
            continue
        if data.draw(st.booleans()):
            node[path[-1]] = data.draw(JUNK)
        else:
            node.pop(path[-1], None)
    try:
        p = write_scenario(d)
    except yaml.YAMLError:
        return
    try:
        assert isinstance(load_scenario(p), Scenario)
    except ConfigError:
        pass


def test_start_velocity_sets_a_dynamic_plant_and_is_refused_by_a_kinematic_one(root, write_scenario):
    data = yaml.safe_load((root / "scenarios/book/t5c_extended_integrator.yaml").read_text())
    sc = load_scenario(write_scenario(data))
    assert list(sc.start_state[3:]) == [-1.0, 1.0]
    d = yaml.safe_load((root / "scenarios/default.yaml").read_text())
    d["start_velocity"] = [0.5, 0.0]
    with pytest.raises(ConfigError) as e:
        load_scenario(write_scenario(d, "kin.yaml"))
    assert e.value.field == "start_velocity"


def test_dynamic_plants_take_no_kinematic_limits_and_no_kinematic_law(root, write_scenario):
    from wmr_sense.robots import load_robot

    with pytest.raises(ConfigError) as e:
        load_robot({"model": "omni3_dynamic", "geometry": {}, "limits": {"wheel_speed_rad_s": 5},
                    "footprint": {"shape": "circle", "radius_m": 0.2, "height_m": 0.2}}, "r.yaml")
    assert e.value.field == "limits"
    data = yaml.safe_load((root / "scenarios/book/t7_omni_resolved_acceleration.yaml").read_text())
    data["controller"] = {"type": "lyapunov_tracking"}
    with pytest.raises(ConfigError) as e:
        load_scenario(write_scenario(data))
    assert e.value.field == "controller.type" and "torque" in e.value.message


def test_overrides_are_not_mutated_and_hash_follows_referenced_files(root, tmp_path, write_scenario):
    over = {"controller": {"type": "lyapunov_tracking", "rate_hz": 20}, "controller.K_x": 2.0}
    before = copy.deepcopy(over)
    load_scenario(root / "scenarios/default.yaml", over)
    assert over == before
    d = yaml.safe_load((root / "scenarios/default.yaml").read_text())
    gyro = tmp_path / "gyro.yaml"
    gyro.write_text((root / "sensors/gyro_mems.yaml").read_text())
    d["sensors"]["gyro"]["spec"] = str(gyro)
    h1 = load_scenario(write_scenario(d)).config_hash
    gyro.write_text(gyro.read_text() + "\n# a comment changes the file\n")
    h2 = load_scenario(write_scenario(d)).config_hash
    assert h1 != h2
