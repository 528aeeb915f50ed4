"""Every subcommand answers bad arguments with the one-line form and exit 2: argparse's own
refusals end in ``error: <command line>:OPTION: ...`` after the usage block; the commands' own
checks are exactly one line."""
from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from study_helpers import BASE_SCENARIO
from wmr_sense.cli import build_parser, join_negative_values, main

ROOT = Path(__file__).resolve().parent.parent
OMNI = str(ROOT / "scenarios" / "omni_office.yaml")
COMMANDS = sorted(build_parser()._subparsers._group_actions[0].choices)


def test_the_command_list_is_the_one_tested():
    assert COMMANDS == sorted(VALUE_MISTAKES)


@pytest.mark.parametrize("command", COMMANDS)
def test_an_unknown_option_ends_in_the_one_line_form(command, capsys):
    assert main([command, "x.yaml", "--no-such-option"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[0].startswith("usage: wmr-sense")
    assert re.fullmatch(r"error: <command line>:\S+: (unknown option or extra argument|required)", err[-1]), err
    assert not any("Traceback" in line for line in err)


@pytest.mark.parametrize("command", [c for c in COMMANDS if c != "worlds"])
def test_missing_arguments_end_in_the_one_line_form(command, capsys):
    assert main([command]) == 2
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert last.startswith("error: <command line>:") and last.endswith(": required"), last


def test_a_type_error_keeps_the_usage_and_ends_in_the_one_line_form(capsys):
    assert main(["run", BASE_SCENARIO, "--seed", "abc"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[0].startswith("usage: wmr-sense run") and len(err) > 1
    assert err[-1] == "error: <command line>:--seed: invalid int value: 'abc'"


# One mistaken value per command, refused by the command itself: (argv, text in the line).
VALUE_MISTAKES = {
    "compare": (["compare", BASE_SCENARIO, "--converge-m", "-1"], "<command line>:--converge-m: must be a positive"),
    "export-bag": (["export-bag", "{tmp}/none", "--out", "{tmp}/b.mcap"], "none:RUN_DIR: no such folder"),
    "import-robot": (["import-robot", "{tmp}/none.urdf", "--out", "{tmp}/r.yaml"], "none.urdf:URDF: no such file"),
    "import-world": (["import-world", "{tmp}/none.sdf", "--out", "{tmp}/w"], "none.sdf:SRC: no such file"),
    "frames": (["frames", OMNI, "--out", "{tmp}/f", "--every", "0"], "<command line>:--every: must be >= 1"),
    "gps-map": (["gps-map", "campus", "--out", "{tmp}/m.png", "--height", "nan"], "<command line>:--height: must be"),
    "noise-id": (["noise-id", "{tmp}/none.csv", "--sensor", "gyro", "--out", "{tmp}/o", "--rate-hz", "-1"],
                 "<command line>:--rate-hz: must be a positive"),
    "render": (["render", OMNI, "--at", "14,3.75,0", "--out", "{tmp}/a.png", "--perspective", "0,0,60",
                "--perspective-out", "{tmp}/v.png", "--perspective-size", "0x0"], "<command line>:--perspective-size:"),
    "run": (["run", BASE_SCENARIO, "--out", "{tmp}/r", "--duration", "-3"], "<command line>:--duration: must be"),
    "sense": (["sense", BASE_SCENARIO, "--at", "1,2"], "<command line>:--at: expected X,Y,YAW"),
    "study": (["study", "{tmp}/s.yaml", "--out", "{tmp}/o", "--scheduler", "nonsense"],
              "<command line>:--scheduler: expected tcp://HOST:PORT"),
    "study-report": (["study-report", "{tmp}/none"], "DIR: "),
    "validate": (["validate", "{tmp}/none.yaml"], "none.yaml"),
    "worlds": (["worlds", "extra"], "<command line>:extra: unknown option or extra argument"),
}


@pytest.mark.parametrize("command", sorted(VALUE_MISTAKES))
def test_every_command_refuses_a_bad_value_in_one_line(command, tmp_path, capsys):
    argv, text = VALUE_MISTAKES[command]
    assert main([a.format(tmp=tmp_path) for a in argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    if command != "worlds":                      # argparse's own refusal keeps its usage block
        assert len(err) == 1, err
    assert err[-1].startswith("error: ") and text in err[-1], err
    assert list(tmp_path.iterdir()) == []        # nothing written


@pytest.mark.parametrize("argv,text", [
    (["gps-map", "campus", "--out", "{tmp}/m.png", "--time", "inf"], "--time: must be"),
    (["gps-map", "campus", "--out", "{tmp}/m.png", "--spacing", "0.001"], "--spacing:"),
    (["render", OMNI, "--at", "14,3.75,0", "--out", "{tmp}/a.png", "--panorama", "{tmp}/p.png",
      "--panorama-width", "0"], "--panorama-width: must be a whole number from 16"),
    (["render", OMNI, "--at", "14,3.75,0", "--out", "{tmp}/a.png", "--perspective", "0,0,60",
      "--perspective-out", "{tmp}/v.png", "--perspective-size", "100000x100000"], "--perspective-size:"),
    (["render", OMNI, "--at", "14,3.75,0", "--out", "{tmp}"], "is a folder"),
    (["study", "{tmp}/s.yaml", "--out", "{tmp}/o", "--scale", "0"], "--scale:"),
    (["sense", BASE_SCENARIO, "--at", "14,3.75,0", "--seed", "-1"], "--seed:"),
])
def test_more_bad_values_are_one_line(argv, text, tmp_path, capsys):
    (tmp_path / "s.yaml").write_text("name: x\n")
    args = [a.format(tmp=tmp_path) for a in argv]
    assert main(args) == 2
    err = [line for line in capsys.readouterr().err.strip().splitlines() if line.startswith("error:")]
    assert len(err) == 1 and text in err[0], err


def test_a_negative_first_number_is_a_value_not_an_option():
    assert join_negative_values(["sense", "s.yaml", "--at", "-0.55,0.55,0", "--seed", "-1"]) == \
        ["sense", "s.yaml", "--at=-0.55,0.55,0", "--seed=-1"]
    assert join_negative_values(["--at=-1,0,0", "-h"]) == ["--at=-1,0,0", "-h"]
    args = build_parser().parse_args(join_negative_values(["render", "s.yaml", "--at", "-0.55,0.55,0", "--out",
                                                           "a.png", "--perspective", "-30,-10,60"]))
    assert args.at == "-0.55,0.55,0" and args.perspective == "-30,-10,60"


@pytest.fixture
def box_scenario(tmp_path, box_world) -> Path:
    """A compass on a robot in the 10 m x 10 m box room centred on the origin (pillar at (2, 2))."""
    data = {"name": "box", "world": str(box_world), "robot": str(ROOT / "robots" / "pioneer.yaml"),
            "start_pose": [0, 0, 0], "duration_s": 1, "seed": 1, "physics_rate_hz": 100,
            "sensors": {"compass": {"spec": str(ROOT / "sensors" / "compass_digital.yaml")}},
            "estimator": {"type": "truth"},
            "controller": {"type": "lyapunov_tracking", "rate_hz": 20, "K_x": 1.0, "K_phi": 3.0},
            "reference": {"type": "line", "start": [0, 0], "heading_deg": 0, "speed_m_s": 0.1}}
    path = tmp_path / "box.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_sense_at_a_negative_pose_works_and_outside_or_inside_a_wall_is_refused(box_scenario, capsys):
    assert main(["sense", str(box_scenario), "--at", "-0.55,-3,0"]) == 0
    assert capsys.readouterr().out.startswith("compass:")
    assert main(["sense", str(box_scenario), "--at", "-50,0,0"]) == 2
    assert capsys.readouterr().err.strip() == ("error: <command line>:--at: (-50, 0) lies outside the world "
                                               "'box_world' (x -5.20..5.20 m, y -5.20..5.20 m)")
    assert main(["sense", str(box_scenario), "--at", "2.1,1.9,0"]) == 2
    assert "lies inside the obstacle 'pillar'" in capsys.readouterr().err
    assert main(["sense", str(box_scenario), "--at", "5.1,0,0"]) == 2
    assert "lies inside the obstacle 'walls'" in capsys.readouterr().err


def test_a_reader_that_leaves_early_gives_no_traceback(tmp_path):
    """``wmr-sense ... | head``: the pipe closes before the command has printed; no traceback,
    the command's own exit status."""
    import subprocess
    import sys

    proc = subprocess.Popen([sys.executable, "-m", "wmr_sense.cli", "worlds"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, cwd=tmp_path)
    proc.stdout.close()                      # the reader is gone before the first line
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 0, err
    assert "Traceback" not in err and "BrokenPipe" not in err
