"""The package as a user installs it: shipped names resolve from any folder, a missing system
library or optional extra is one clear line, and the documents refer only to what a user has."""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from wmr_sense.config import PROJECT_ROOT, resolve_shipped

ROOT = Path(__file__).resolve().parent.parent

NO_LIBUSB = ("import ctypes\n"
             "real = ctypes.CDLL\n"
             "def fake(name, *a, **k):\n"
             "    if 'libusb' in str(name): raise OSError(name)\n"
             "    return real(name, *a, **k)\n"
             "ctypes.CDLL = fake\n")


def _python(code: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=cwd, timeout=120)


def test_without_libusb_the_package_imports_and_open3d_modules_raise_import_error(tmp_path):
    code = NO_LIBUSB + (
        "import wmr_sense, wmr_sense.config, wmr_sense.sim.scenario\n"   # no Open3D needed for these
        "try:\n"
        "    import wmr_sense.world\n"
        "except ImportError as exc:\n"
        "    print(type(exc).__name__, exc)\n"
        "else:\n"
        "    print('imported')\n")
    r = _python(code, tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("MissingSystemLibrary ") and "libusb-1.0-0" in r.stdout
    assert r.stdout.count("\n") == 1


def test_without_libusb_the_command_line_gives_one_line(tmp_path):
    r = _python(NO_LIBUSB + "import sys\nfrom wmr_sense.cli import main\nsys.exit(main(['worlds']))\n", tmp_path)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "apt-get install" in lines[0], r.stderr


def test_dask_options_without_dask_say_which_extra(monkeypatch):
    from wmr_sense.errors import WmrSenseError
    from wmr_sense.studies.runners import DaskRunner

    monkeypatch.setitem(sys.modules, "distributed", None)      # import distributed -> ImportError
    with pytest.raises(WmrSenseError, match=r"pip install 'wmr-sense\[dask\]'"):
        DaskRunner(workers=1)


def test_shipped_names_resolve_from_another_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    want = PROJECT_ROOT / "scenarios" / "default.yaml"
    assert resolve_shipped("default", "scenarios") == want
    assert resolve_shipped("default.yaml", "scenarios") == want
    assert resolve_shipped("scenarios/default.yaml", "scenarios") == want
    assert resolve_shipped("gyro_grade", "studies") == PROJECT_ROOT / "studies" / "gyro_grade.yaml"
    assert resolve_shipped("nothing_like_it", "scenarios") == Path("nothing_like_it")
    (tmp_path / "default").write_text("name: mine\n")      # a file in the working folder comes first
    assert resolve_shipped("default", "scenarios") == Path("default")


def test_a_user_scenario_in_another_folder_uses_shipped_world_robot_and_specs(tmp_path, monkeypatch):
    from wmr_sense.sim.scenario import load_scenario

    data = yaml.safe_load((ROOT / "scenarios" / "default.yaml").read_text())
    # world by name, robot, sensor specs and estimator as paths relative to the shipped data
    assert data["world"] == "office" and data["robot"] == "robots/pioneer.yaml"
    assert data["sensors"]["gyro"]["spec"] == "sensors/gyro_mems.yaml" and data["estimator"].startswith("estimators/")
    (tmp_path / "mine.yaml").write_text(yaml.safe_dump(data))
    monkeypatch.chdir(tmp_path)
    sc = load_scenario("mine.yaml")
    assert sc.world.name == "office" and "gyro" in sc.sensors
    assert str(PROJECT_ROOT / "sensors" / "gyro_mems.yaml") in sc.inputs
    assert str(PROJECT_ROOT / "robots" / "pioneer.yaml") in sc.inputs


# ----------------------------------------------------------------------- documents
DOCS = sorted((ROOT / "docs").rglob("*.md")) + [ROOT / "README.md"]
SHIPPED = sorted(p for folder in ("worlds", "robots", "sensors", "estimators", "scenarios", "studies", "examples")
                 for p in (ROOT / folder).rglob("*") if p.suffix in (".yaml", ".ipynb"))
PLANNING = re.compile(r"\bissues?\s*#?\s*\d+|(?<![\w&])#\d{1,4}\b|\bhelper sessions?\b|\bplanning notes?\b", re.I)
OUTSIDE = re.compile(r"(?<![\w.])(?:/(?:work|root)/\S*|shared/(?:book|design|notes)/\S*)")
LINK = re.compile(r"\]\(([^)#\s]+)(?:#[^)]*)?\)")


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_documents_refer_only_to_what_a_user_has(doc):
    text = doc.read_text()
    for pattern, what in ((PLANNING, "a planning reference"), (OUTSIDE, "a path outside the repository")):
        hits = [m.group() for m in pattern.finditer(text)]
        assert not hits, f"{doc.relative_to(ROOT)} holds {what}: {hits[:5]}"
    for target in LINK.findall(text):
        if re.match(r"^[a-z]+:", target):          # http:, https:, mailto:
            continue
        resolved = (doc.parent / target).resolve()
        assert resolved.is_relative_to(ROOT), f"{doc.relative_to(ROOT)} links outside the repository: {target}"
        assert resolved.exists(), f"{doc.relative_to(ROOT)} links to a missing file: {target}"


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: str(p.relative_to(ROOT)))
def test_shipped_files_refer_only_to_what_a_user_has(path):
    """The comments of shipped files are documents too."""
    text = path.read_text()
    for pattern in (PLANNING, OUTSIDE):
        hits = [m.group() for m in pattern.finditer(text) if not m.group().startswith("#")]
        assert not hits, f"{path.relative_to(ROOT)}: {hits[:5]}"


def test_the_document_check_finds_what_it_looks_for():
    assert PLANNING.search("## Sonar (issue 3)") and PLANNING.search("see #12") and PLANNING.search("Issue #4")
    assert OUTSIDE.search("in /work/shared/book/estimation.md") and OUTSIDE.search("`shared/book/vision.md`")
    assert not PLANNING.search("eq. (5.57), section 12.5, color #fff") and not OUTSIDE.search("docs/python.md")


def test_worlds_with_none_found_is_an_error(tmp_path, monkeypatch, capsys):
    import wmr_sense.world.world as world_module
    from wmr_sense.cli import main

    assert main(["worlds"]) == 0 and "office" in capsys.readouterr().out
    monkeypatch.setattr(world_module, "WORLDS_DIR", tmp_path / "empty")
    assert main(["worlds"]) == 2
    cap = capsys.readouterr()
    assert cap.out == "" and cap.err.startswith("error: no worlds found in ") and cap.err.count("\n") == 1
