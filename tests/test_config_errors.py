"""Bad input files give one ``FILE:FIELD: ...`` line (a ConfigError), never another exception:
the crashes found by fuzzing the shipped files, each as a test, and every shipped file validates."""
from pathlib import Path

import pytest
import yaml

from wmr_sense.cli import main
from wmr_sense.commands.validate import check
from wmr_sense.errors import ConfigError
from wmr_sense.sim.scenario import load_scenario
from wmr_sense.studies.spec import canonical_json

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = sorted(p for d in ("worlds", "robots", "sensors", "estimators", "scenarios", "studies")
                 for p in (ROOT / d).rglob("*.yaml"))


def _data(rel: str) -> dict:
    return yaml.safe_load((ROOT / rel).read_text())


def _write(tmp_path, data, name="bad.yaml") -> Path:
    p = tmp_path / name
    p.write_text(data if isinstance(data, str) else yaml.safe_dump(data))
    return p


def _absolute(scen: dict) -> dict:
    """A shipped scenario's mapping with its file references made absolute (to move it to tmp)."""
    out = dict(scen)
    if isinstance(out.get("robot"), str):
        out["robot"] = str(ROOT / out["robot"])
    if isinstance(out.get("estimator"), str):
        out["estimator"] = str(ROOT / out["estimator"])
    out["sensors"] = {k: ({**v, "spec": str(ROOT / v["spec"])} if "spec" in v else v)
                      for k, v in (out.get("sensors") or {}).items()}
    return out


def _refused(path, field=None, text=None) -> ConfigError:
    with pytest.raises(ConfigError) as err:
        check(str(path))
    e = err.value
    assert "\n" not in e.line() and "\r" not in e.line() and len(e.line()) < 2000
    if field is not None:
        assert e.field == field, e.line()
    if text is not None:
        assert text in e.message, e.line()
    return e


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: str(p.relative_to(ROOT)))
def test_validate_accepts_every_shipped_yaml_file(path, capsys):
    assert main(["validate", str(path)]) == 0, capsys.readouterr().err
    assert capsys.readouterr().err.count("error:") == 0


def test_1_deep_nesting_is_refused_with_its_line(tmp_path):
    p = _write(tmp_path, "name: x\ndescription: " + "[" * 600 + "]" * 600 + "\n")
    _refused(p, "", "nested deeper than 64 levels (line 2)")


@pytest.mark.timeout(60)
def test_2_alias_bomb_is_refused_before_it_expands(tmp_path):
    lines = ["a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 10)]
    p = _write(tmp_path, "\n".join(lines) + "\nmodel: *a9\n")
    _refused(p, "", "once aliases are expanded")


def test_2_a_cyclic_alias_is_refused(tmp_path):
    _refused(_write(tmp_path, "model: &a [*a]\n"), "", "cycle")


@pytest.mark.parametrize("value", [[1, 2], {"a": 1}])
def test_3_a_list_or_mapping_as_type_name(tmp_path, value):
    data = {**_data("sensors/gyro_mems.yaml"), "type": value}
    _refused(_write(tmp_path, data), "type", "unknown sensor type")


@pytest.mark.parametrize("field", ["world", "robot", "estimator", "sensors.gyro.spec"])
def test_4_a_300_character_file_name_is_not_found(tmp_path, field):
    scen = _absolute(_data("scenarios/proprioceptive_office.yaml"))
    long = "x" * 300 + ".yaml"
    if field == "sensors.gyro.spec":
        scen["sensors"]["gyro"] = {"spec": long}
    else:
        scen[field] = long
    e = _refused(_write(tmp_path, scen), field, "not found")
    assert e.file == str(tmp_path / "bad.yaml")


def test_4_a_300_character_command_line_path(tmp_path, capsys):
    assert main(["validate", str(tmp_path / ("y" * 300 + ".yaml"))]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "file not found" in err and len(err.splitlines()) == 1


@pytest.mark.parametrize("key, value, field", [
    ("physics_rate_hz", 1.0e-300, "physics_rate_hz"),
    ("log_rate_hz", 1.0e-300, "log_rate_hz"),
    ("controller.rate_hz", 1.0e-300, "controller.rate_hz"),
    ("sensors.gyro.rate_hz", 1.0e-9, "sensors.gyro.rate_hz"),
    ("physics_rate_hz", 1.0e9, "physics_rate_hz"),
    ("duration_s", 1.0e300, "duration_s"),
    ("duration_s", 9.0e5, "duration_s"),          # 9e7 ticks would fit, 9e7 at 1 kHz not
])
def test_5_rates_and_durations_are_bounded(key, value, field):
    over = {key: value, "physics_rate_hz": 1000.0} if key == "duration_s" and value < 1e6 else {key: value}
    with pytest.raises(ConfigError) as err:
        load_scenario(ROOT / "scenarios/proprioceptive_office.yaml", over)
    assert err.value.field == field


def test_6_references_are_checked_at_load():
    with pytest.raises(ConfigError) as err:
        load_scenario(ROOT / "scenarios/book/t7_omni_resolved_acceleration.yaml", {"reference.ramp_s": 1.0e19})
    assert err.value.field == "reference.ramp_s"
    spline = {"type": "spline", "waypoints": [[0.0, 0.0], [-1.0, -9e18], [1.0, 1.0]]}
    with pytest.raises(ConfigError) as err:
        load_scenario(ROOT / "scenarios/default.yaml", {"reference": spline})
    assert err.value.field == "reference.waypoints[1][1]"
    with pytest.raises(ConfigError) as err:   # a ramp longer than the path takes to run
        load_scenario(ROOT / "scenarios/default.yaml",
                      {"reference": {"type": "spline", "waypoints": [[0, 0], [1, 0]], "ramp_s": 5.0}})
    assert err.value.field == "reference" and "ramp_s" in err.value.message


@pytest.mark.parametrize("base, change, field", [
    ("gps_standalone", {"uere_sigma_m": 1e308}, "uere_sigma_m"),
    ("gps_standalone", {"velocity_sigma_m_s": 1e-300}, "velocity_sigma_m_s"),
    ("laser_sick_lms200", {"resolution_deg": 5e-10}, "resolution_deg"),
    ("sonar_polaroid", {"ray_spacing_deg": 1e-6}, "ray_spacing_deg"),
    ("camera_pinhole_vga", {"width": 10 ** 7}, "width"),
])
def test_7_size_and_noise_fields_are_bounded(tmp_path, base, change, field):
    _refused(_write(tmp_path, {**_data(f"sensors/{base}.yaml"), **change}), field)


def test_7_particle_counts_are_bounded(tmp_path):
    _refused(_write(tmp_path, {**_data("estimators/pf_laser_map.yaml"), "particles": 10 ** 9}), "particles")


@pytest.mark.parametrize("value, what", [("!!binary aGVsbG8=", "binary"), ("!!timestamp 2026-01-01", "timestamp"),
                                         ("!!set {a, b}", "set")])
def test_8_study_values_json_does_not_know_are_refused_at_load(tmp_path, value, what):
    text = (ROOT / "studies/gyro_grade.yaml").read_text() + f"\nextra: {value}\n"
    _refused(_write(tmp_path, text), "", f"values of type {what} are not allowed")


def test_8_mixed_key_types_are_refused_and_canonical_json_is_robust(tmp_path):
    text = (ROOT / "studies/gyro_grade.yaml").read_text() + "\nextra: {1: 2, a: 3}\n"
    _refused(_write(tmp_path, text), "", "a key must be a name (text), not int")
    assert canonical_json({1: b"x", "a": {2.5: None}}) == '{"1":"b\'x\'","a":{"2.5":null}}'


def _world_with_mesh(tmp_path, ply: str) -> Path:
    (tmp_path / "m.ply").write_text(ply)
    world = _data("worlds/open_plane/world.yaml")
    world["meshes"] = [{"name": "m", "file": "m.ply", "material": next(iter(world["materials"]))}]
    return _write(tmp_path, world, "world.yaml")


PLY = ("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 {k}\n")


def test_9_a_face_index_beyond_the_vertices_is_refused(tmp_path):
    assert check(str(_world_with_mesh(tmp_path, PLY.format(k=2)))) == "world"
    e = _refused(_world_with_mesh(tmp_path, PLY.format(k=7)), "meshes[0].file", "face index outside its 3 vertices")
    assert e.file == str(tmp_path / "world.yaml")


def test_9_an_empty_or_non_finite_mesh_is_refused(tmp_path):
    _refused(_world_with_mesh(tmp_path, PLY.replace("0 1 0\n", "0 nan 0\n").format(k=2)), "meshes[0].file",
             "non-finite")
    _refused(_world_with_mesh(tmp_path, "ply\n"), "meshes[0].file")


@pytest.mark.parametrize("number", ["9223372036854775808", "-9223372036854775809", "9" * 5000])
def test_integers_beyond_64_bits_are_refused(tmp_path, number):
    _refused(_write(tmp_path, f"name: x\nseed: {number}\n"), "", "integer beyond 64 bits (line 2)")


def test_10_duplicate_keys_are_refused_with_the_line(tmp_path):
    text = (ROOT / "robots/pioneer.yaml").read_text() + "\nmodel: car_rear\n"
    n = text.count("\n")
    _refused(_write(tmp_path, text), "", f"key 'model' is given twice (first on line")
    assert f"(line {n})" in _refused(_write(tmp_path, text)).message


def test_11_a_newline_in_a_value_stays_on_one_line(tmp_path, capsys):
    scen = {**_absolute(_data("scenarios/proprioceptive_office.yaml")), "world": "off\nice\r\x1b[31m"}
    p = _write(tmp_path, scen)
    assert main(["validate", str(p)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "\x1b" not in err and "off\\nice" in err


def test_11_a_huge_value_is_cut_in_the_message():
    e = ConfigError("f.yaml", "a.b", "unknown value " + "z" * 100_000)
    assert len(e.line()) < 1000 and e.line().startswith("f.yaml:a.b: unknown value zzz")


def test_12_the_shipped_controller_set_validates():
    assert check(str(ROOT / "scenarios/book/compare/parking.yaml")) == "controller set"


def test_12_a_bad_controller_set_names_the_entry(tmp_path):
    data = {"polar": {"type": "polar_parking", "rate_hz": 100, "K1": -3.0, "K2": 6.0, "q2": 1.0}}
    _refused(_write(tmp_path, data), "polar.K1")


def test_a_missing_referenced_file_names_the_referrer_and_the_closest_name(tmp_path):
    scen = _absolute(_data("scenarios/proprioceptive_office.yaml"))
    scen["sensors"]["gyro"] = {"spec": str(ROOT / "sensors/gyro_memz.yaml")}
    e = _refused(_write(tmp_path, scen), "sensors.gyro.spec", "file not found")
    assert e.file == str(tmp_path / "bad.yaml") and "did you mean 'gyro_mems.yaml'?" in e.message


def test_an_unknown_key_suggests_the_closest_allowed_key():
    with pytest.raises(ConfigError) as err:
        load_scenario(ROOT / "scenarios/default.yaml", {"controller.Kx": 1.0})
    assert err.value.field == "controller.Kx" and "did you mean 'K_x'?" in err.value.message


def test_a_start_pose_far_outside_the_world_is_refused():
    with pytest.raises(ConfigError) as err:
        load_scenario(ROOT / "scenarios/default.yaml", {"start_pose": [100_000.0, 100_000.0, 0.0]})
    assert err.value.field == "start_pose" and "outside the world" in err.value.message
    load_scenario(ROOT / "scenarios/default.yaml", {"start_pose": [14.0, 3.75, 0.0]})


@pytest.mark.parametrize("name", ["..", ".", "a/b", "x y"])
def test_a_scenario_name_must_be_file_name_safe(name):
    with pytest.raises(ConfigError) as err:
        load_scenario(ROOT / "scenarios/default.yaml", {"name": name})
    assert err.value.field == "name"
