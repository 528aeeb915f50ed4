"""What a command may replace: only what wmr-sense wrote (the marker rule), checked before any
work; a killed or failed run keeps the previous output, and the next run cleans its temporary."""
from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from study_helpers import BASE_SCENARIO, write_study
from wmr_sense.cli import main
from wmr_sense.errors import ConfigError
from wmr_sense.outputs import (MARKER, check_file, clean_stale, figure_png, png_bytes, replacing_folder, safe_name,
                               write_png)

ROOT = Path(__file__).resolve().parent.parent
OMNI = str(ROOT / "scenarios" / "omni_office.yaml")


def snapshot(folder: Path) -> dict:
    """Every file below ``folder`` (hidden ones too) with its bytes."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture
def users_folder(tmp_path) -> Path:
    folder = tmp_path / "Documents"
    (folder / "taxes").mkdir(parents=True)
    (folder / "taxes" / "2026.txt").write_text("keep me")
    (folder / "notes.md").write_text("mine")
    return folder


def short_run(out: Path, *extra: str) -> int:
    return main(["run", BASE_SCENARIO, "--out", str(out), "--duration", "0.5", "--quiet", *extra])


FOLDER_COMMANDS = {
    "run": lambda out, tmp: ["run", BASE_SCENARIO, "--out", str(out), "--duration", "0.5", "--quiet"],
    "frames": lambda out, tmp: ["frames", OMNI, "--out", str(out), "--duration", "0.1"],
    "compare": lambda out, tmp: ["compare", BASE_SCENARIO, "--out", str(out), "--duration", "0.5"],
    "study": lambda out, tmp: ["study", str(write_study(tmp)), "--out", str(out), "--workers", "1", "--quiet"],
    "study-report": lambda out, tmp: ["study-report", str(out)],
}


@pytest.mark.parametrize("command", sorted(FOLDER_COMMANDS))
def test_a_users_folder_is_never_modified_by_any_command(command, users_folder, tmp_path, capsys):
    before = snapshot(users_folder)
    assert main(FOLDER_COMMANDS[command](users_folder, tmp_path)) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{users_folder} exists and is not a wmr-sense" in err[0], err
    assert err[0].endswith("(choose another or remove it)")
    assert snapshot(users_folder) == before
    assert not [p for p in users_folder.parent.iterdir() if p.name.startswith(".")]      # no temporaries


@pytest.mark.parametrize("command", ["run", "compare", "study"])
def test_a_file_given_as_output_folder_is_refused_and_kept(command, tmp_path, capsys):
    f = tmp_path / "results.txt"
    f.write_text("data")
    assert main(FOLDER_COMMANDS[command](f, tmp_path)) == 2
    assert f"error: --out: {f} exists and is not a wmr-sense" in capsys.readouterr().err
    assert f.read_text() == "data"


@pytest.mark.parametrize("command", ["run", "compare", "study"])
@pytest.mark.parametrize("where", ["file_parent", "proc"])
def test_an_output_under_an_impossible_parent_is_one_line(command, where, tmp_path, capsys):
    if where == "file_parent":
        (tmp_path / "plain").write_text("x")
        out = tmp_path / "plain" / "sub"
    else:
        out = Path("/proc/no_such_pid_dir/sub")
    assert main(FOLDER_COMMANDS[command](out, tmp_path)) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: --out: cannot create"), err
    if where == "file_parent":
        assert (tmp_path / "plain").read_text() == "x"


def test_the_current_folder_is_never_an_output(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / MARKER).write_text(json.dumps({"software": "wmr-sense", "command": "run"}))
    assert main(["run", BASE_SCENARIO, "--out", ".", "--duration", "0.5"]) == 2
    assert "holds the current folder" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == [MARKER]


def test_a_scenario_named_dotdot_run_without_out_deletes_nothing(tmp_path, monkeypatch, capsys):
    data = yaml.safe_load(Path(BASE_SCENARIO).read_text())
    data.update(name="..", robot=str(ROOT / data["robot"]))
    work = tmp_path / "work"
    work.mkdir()
    (work / "keep.txt").write_text("keep")
    scenario = work / "s.yaml"
    scenario.write_text(yaml.safe_dump(data))
    monkeypatch.chdir(work)
    assert main(["run", str(scenario), "--duration", "0.5"]) == 2
    assert capsys.readouterr().err.count("\n") == 1
    assert (work / "keep.txt").read_text() == "keep" and sorted(p.name for p in tmp_path.iterdir()) == ["work"]


@pytest.mark.parametrize("name", ["", ".", "..", "a/b", "a\\b"])
def test_a_derived_folder_name_must_be_a_plain_name(name):
    with pytest.raises(ConfigError, match="cannot name an output folder"):
        safe_name(name, "s.yaml", "name")
    assert safe_name("ok_name-1.2", "s.yaml", "name") == "ok_name-1.2"


def test_an_earlier_output_is_replaced_whole_and_no_plots_writes_the_tables_only(tmp_path, capsys):
    out = tmp_path / "out"
    assert short_run(out) == 0
    marker = json.loads((out / MARKER).read_text())
    assert marker["software"] == "wmr-sense" and marker["command"] == "run" and marker["version"]
    (out / "left_over.txt").write_text("from an earlier run")
    capsys.readouterr()
    assert short_run(out, "--no-plots") == 0
    printed = capsys.readouterr().out
    assert sorted(p.name for p in out.iterdir()) == sorted([MARKER, "measurements.parquet", "signals.parquet",
                                                            "summary.json"])
    assert printed.index("tracking: RMS") < printed.index("wrote 3 files:")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_the_figures_are_printed_before_the_plots_are_written(tmp_path, monkeypatch, capsys):
    import wmr_sense.sim.run as run_module

    seen = []
    real = run_module.write_plots

    def record(folder, *a):
        seen.append(capsys.readouterr().out)
        return real(folder, *a)

    monkeypatch.setattr(run_module, "write_plots", record)
    assert short_run(tmp_path / "out") == 0
    assert len(seen) == 1 and "tracking: RMS" in seen[0]


def test_a_run_that_fails_while_writing_keeps_the_earlier_output(tmp_path, monkeypatch):
    import wmr_sense.sim.run as run_module

    out = tmp_path / "out"
    assert short_run(out) == 0
    before = snapshot(out)

    def broken(*a):
        raise RuntimeError("disk trouble")

    monkeypatch.setattr(run_module, "write_plots", broken)
    with pytest.raises(RuntimeError):
        short_run(out)
    assert snapshot(out) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_a_run_killed_mid_run_keeps_the_previous_output_and_the_next_run_cleans_up(tmp_path):
    out = tmp_path / "out"
    assert short_run(out) == 0
    before = snapshot(out)
    proc = subprocess.Popen([sys.executable, "-m", "wmr_sense.cli", "run", BASE_SCENARIO, "--out", str(out),
                             "--duration", "3000", "--quiet"], start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 120
        while time.time() < deadline and not list(tmp_path.glob(".out.wmr-tmp-*")):
            time.sleep(0.05)
        time.sleep(0.5)
        assert proc.poll() is None, "the run ended before it could be killed"
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    stale = list(tmp_path.glob(".out.wmr-tmp-*"))
    assert len(stale) == 1 and (stale[0] / MARKER).is_file()
    assert snapshot(out) == before                         # the previous output is whole
    users = tmp_path / ".out.wmr-tmp-users"                 # our naming but not our marker: kept
    users.mkdir()
    (users / "x").write_text("x")
    assert short_run(out) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [".out.wmr-tmp-users", "out"]


def test_a_live_temporary_is_never_cleaned(tmp_path):
    out = tmp_path / "out"
    with replacing_folder(out, "run") as tmp:
        (tmp / "a").write_text("a")
        assert clean_stale(out) == [] and tmp.is_dir()
    assert (out / "a").read_text() == "a" and not tmp.exists()


def test_an_exception_inside_leaves_neither_folder_nor_temporary(tmp_path):
    with pytest.raises(KeyError):
        with replacing_folder(tmp_path / "out", "run"):
            raise KeyError("x")
    assert list(tmp_path.iterdir()) == []


def test_only_pngs_that_wmr_sense_wrote_are_replaced(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from PIL import Image

    ours = write_png(tmp_path / "a.png", png_bytes(np.zeros((4, 5, 3), np.uint8)), "--out")
    assert check_file(ours, "--out") == ours
    assert Image.open(ours).size == (5, 4)
    fig = plt.figure()
    write_png(tmp_path / "fig.png", figure_png(fig), "--out")
    assert check_file(tmp_path / "fig.png", "--out")
    Image.fromarray(np.zeros((4, 4), np.uint8)).save(tmp_path / "foreign.png")    # a PNG, not ours
    fig = plt.figure()
    fig.savefig(tmp_path / "matplotlib.png")                                       # Software: Matplotlib
    plt.close(fig)
    for name in ("foreign.png", "matplotlib.png"):
        before = (tmp_path / name).read_bytes()
        with pytest.raises(Exception, match="exists and is not a PNG written by wmr-sense"):
            write_png(tmp_path / name, png_bytes(np.zeros((2, 2, 3), np.uint8)), "--out")
        assert (tmp_path / name).read_bytes() == before
    depth = np.array([[0, 65535], [1000, 7]], np.uint16)
    write_png(tmp_path / "d.png", png_bytes(depth), "--depth-out")
    assert np.array_equal(np.asarray(Image.open(tmp_path / "d.png")), depth)


@pytest.mark.parametrize("argv", [
    ["render", OMNI, "--at", "14,3.75,0", "--out", "{file}"],
    ["render", OMNI, "--at", "14,3.75,0", "--out", "{new}", "--depth-out", "{file}"],
    ["gps-map", "campus", "--out", "{file}", "--spacing", "8"],
    ["sense", BASE_SCENARIO, "--at", "14,3.75,0", "--plot", "{file}"],
])
def test_file_commands_never_overwrite_a_users_file(argv, tmp_path, capsys):
    users = tmp_path / "holiday.png"
    users.write_bytes(b"\x89PNG not really")
    args = [a.format(file=users, new=tmp_path / "new.png") for a in argv]
    assert main(args) == 2
    assert capsys.readouterr().err.strip() == (f"error: {args[args.index(str(users)) - 1]}: {users} exists and is "
                                               f"not a PNG written by wmr-sense (choose another or remove it)")
    assert users.read_bytes() == b"\x89PNG not really"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["holiday.png"]          # nothing else written


def test_render_checks_every_option_before_rendering_and_lists_every_file(tmp_path, capsys):
    bad = ["render", OMNI, "--at", "14,3.75,0", "--out", str(tmp_path / "sub" / "a.png"),
           "--panorama", str(tmp_path / "sub" / "p.png"), "--panorama-width", "0"]
    assert main(bad) == 2 and not (tmp_path / "sub").exists()
    assert main(["render", OMNI, "--at", "14,3.75,0", "--out", str(tmp_path)]) == 2       # a folder
    assert "is a folder" in capsys.readouterr().err
    same = ["render", OMNI, "--at", "14,3.75,0", "--out", str(tmp_path / "a.png"), "--depth-out", str(tmp_path / "a.png")]
    assert main(same) == 2 and "is also given to --out" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_a_study_store_that_is_empty_or_foreign_is_refused_and_kept(tmp_path, capsys):
    study = write_study(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    db = out / "study.sqlite"
    db.write_bytes(b"")
    assert main(["study", str(study), "--out", str(out), "--workers", "1", "--quiet"]) == 2
    err = [line for line in capsys.readouterr().err.splitlines() if line.startswith("error:")]
    assert len(err) == 1 and "is not a wmr-sense study store" in err[0], err
    assert db.read_bytes() == b""
    assert main(["study-report", str(out)]) == 2
    db.unlink()
    with sqlite3.connect(db) as conn:
        conn.execute("CREATE TABLE photos (name TEXT)")
    conn.close()
    before = db.read_bytes()
    assert main(["study", str(study), "--out", str(out), "--workers", "1", "--quiet"]) == 2
    assert "is not a wmr-sense study store" in capsys.readouterr().err
    assert db.read_bytes() == before
    assert main(["study-report", str(out)]) == 2
    assert "is not a wmr-sense study store" in capsys.readouterr().err


def test_a_study_resumes_in_its_own_folder_and_refuses_a_run_output(tmp_path, capsys):
    from study_helpers import InProcessRunner

    from wmr_sense.studies import run_study

    study = write_study(tmp_path)
    out = tmp_path / "study_out"
    run_study(study, out, InProcessRunner(), report=False)
    assert json.loads((out / MARKER).read_text())["command"] == "study"
    again = InProcessRunner()
    assert run_study(study, out, again, report=False).skipped == 4 and again.ran == []
    assert main(["run", BASE_SCENARIO, "--out", str(out), "--duration", "0.5"]) == 2      # never replaced
    assert "holds a study" in capsys.readouterr().err
    run_out = tmp_path / "run_out"
    assert short_run(run_out) == 0
    capsys.readouterr()
    assert main(["study", str(study), "--out", str(run_out), "--workers", "1", "--quiet"]) == 2
    assert "is a wmr-sense 'run' output, not a study folder" in capsys.readouterr().err
    assert main(["study-report", str(run_out)]) == 2


@pytest.mark.parametrize("argv", [
    ["render", OMNI, "--at", "14,3.75,0", "--out", "{bad}"],
    ["gps-map", "campus", "--out", "{bad}"],
    ["sense", BASE_SCENARIO, "--at", "14,3.75,0", "--plot", "{bad}"],
])
def test_a_file_under_an_impossible_parent_is_one_line(argv, tmp_path, capsys):
    (tmp_path / "plain").write_text("x")
    assert main([a.format(bad=tmp_path / "plain" / "a.png") for a in argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cannot create" in err[0] and "is not a folder" in err[0], err
    assert (tmp_path / "plain").read_text() == "x"


def test_a_too_long_output_name_is_one_line_and_creates_nothing(tmp_path, capsys):
    name = "a" * 300
    for argv in (["run", BASE_SCENARIO, "--out", str(tmp_path / name), "--duration", "0.5"],
                 ["run", BASE_SCENARIO, "--out", str(tmp_path / "c" / name / "x"), "--duration", "0.5"],
                 ["sense", BASE_SCENARIO, "--at", "14,3.75,0", "--plot", str(tmp_path / name / "a.png")]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "is too long" in err, err
    assert list(tmp_path.iterdir()) == []


def test_a_refused_name_with_a_newline_stays_one_line(tmp_path, capsys):
    users = tmp_path / "new\nline"
    users.mkdir()
    assert main(["run", BASE_SCENARIO, "--out", str(users), "--duration", "0.5"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "new\\nline exists and is not a wmr-sense output folder" in err, err
