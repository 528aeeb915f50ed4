"""The built package works outside the repository: the sdist holds the data and the tests, and
the wheel built from it, installed into a fresh virtual environment, lists the shipped worlds,
validates a shipped scenario and runs one by name from an unrelated folder.

The fresh environment gets the wheel only (``--no-deps``); its dependencies come from this
environment's site-packages through a ``.pth`` line (so the test does not download about 1 GB
again).  A ``.pth`` line adds the folder to ``sys.path`` after the environment's own
site-packages and runs no ``.pth`` file inside it, so the editable install of this checkout is
not seen: the test asserts that ``wmr_sense`` is imported from the fresh environment."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import sysconfig
import tarfile
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def dist(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("dist")
    r = subprocess.run([sys.executable, "-m", "build", "--outdir", str(out), str(ROOT)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    return out


@pytest.fixture(scope="module")
def venv(dist, tmp_path_factory) -> Path:
    """A fresh venv holding the built wheel; the dependencies come from this environment."""
    env = tmp_path_factory.mktemp("venv") / "env"
    subprocess.run([sys.executable, "-m", "venv", str(env)], check=True, timeout=300)
    py = env / "bin" / "python"
    site = Path(subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                               capture_output=True, text=True, check=True).stdout.strip())
    (site / "wmr_sense_test_deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    wheel = next(dist.glob("*.whl"))
    r = subprocess.run([str(py), "-m", "pip", "install", "--no-deps", "--no-index", str(wheel)],
                       capture_output=True, text=True, timeout=300, env=_clean_env())
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    return env


def _clean_env() -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    env["PYTHONNOUSERSITE"] = "1"
    return env


def _wmr(venv: Path, cwd: Path, *args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([str(venv / "bin" / "wmr-sense"), *args], capture_output=True, text=True,
                          cwd=cwd, env=_clean_env(), timeout=timeout)


def test_sdist_holds_data_tests_and_licence(dist):
    names = tarfile.open(next(dist.glob("*.tar.gz"))).getnames()
    top = names[0].split("/")[0]
    rel = {n[len(top) + 1:] for n in names}
    for needed in ("LICENSE", "setup.py", "worlds/office/world.yaml", "worlds/office/wall_n.ply",
                   "scenarios/default.yaml", "sensors/gyro_mems.yaml", "robots/pioneer.yaml",
                   "estimators/ekf_odometry_beacons.yaml", "studies/gyro_grade.yaml",
                   "tests/conftest.py", "tests/test_wheel.py", "docs/python.md"):
        assert needed in rel, needed
    assert not any("__pycache__" in n or n.endswith((".pyc", ".nbi", ".nbc")) for n in rel)


def test_wheel_carries_the_shipped_data(dist):
    names = set(zipfile.ZipFile(next(dist.glob("*.whl"))).namelist())
    for folder in ("worlds", "robots", "sensors", "estimators", "scenarios", "studies"):
        shipped = {str(p.relative_to(ROOT)) for p in (ROOT / folder).rglob("*.yaml")}
        assert shipped and {f"wmr_sense/data/{s}" for s in shipped} <= names, folder
    assert "wmr_sense/py.typed" in names
    assert any(n.endswith("licenses/LICENSE") for n in names)


def test_installed_wheel_runs_from_any_folder(venv, tmp_path):
    where = subprocess.run([str(venv / "bin" / "python"), "-c",
                            "import wmr_sense, wmr_sense.config as c; print(wmr_sense.__file__); print(c.PROJECT_ROOT)"],
                           capture_output=True, text=True, cwd=tmp_path, env=_clean_env(), check=True).stdout.split()
    assert Path(where[0]).is_relative_to(venv) and Path(where[1]).is_relative_to(venv), where
    r = _wmr(venv, tmp_path, "worlds")
    assert r.returncode == 0, r.stderr
    assert {line.split()[0] for line in r.stdout.splitlines()} == {p.parent.name for p in (ROOT / "worlds").glob("*/world.yaml")}
    r = _wmr(venv, tmp_path, "validate", "scenarios/default.yaml", "default", "sensors/gyro_mems.yaml")
    assert r.returncode == 0, r.stderr
    assert r.stdout.count("ok: ") == 3
    r = _wmr(venv, tmp_path, "run", "default", "--duration", "1", "--no-plots", "--quiet", "--out", "run1")
    assert r.returncode == 0, r.stderr
    summary = json.loads((tmp_path / "run1" / "summary.json").read_text())
    assert summary["world"] == "office" and summary["completed"] and summary["sim_time_s"] == pytest.approx(1.0)
    assert (tmp_path / "run1" / "signals.parquet").is_file()
    assert not (tmp_path / "scenarios").exists()   # nothing of the data was needed in the working folder


def test_installed_wheel_without_data_says_so(venv, tmp_path):
    """``worlds`` with no worlds found is an error, not an empty list."""
    code = ("import sys, wmr_sense.world.world as w, pathlib\n"
            "w.WORLDS_DIR = pathlib.Path(sys.argv[1])\n"
            "from wmr_sense.cli import main\n"
            "sys.exit(main(['worlds']))\n")
    r = subprocess.run([str(venv / "bin" / "python"), "-c", code, str(tmp_path / "none")], capture_output=True,
                       text=True, cwd=tmp_path, env=_clean_env())
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.startswith("error: no worlds found") and r.stderr.count("\n") == 1
