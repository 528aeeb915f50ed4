"""scripts/setup.sh when libusb is missing: installs it as root, says what to do otherwise."""
from __future__ import annotations

import os
import stat
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _fake_bin(tmp_path: Path, uid: int) -> Path:
    b = tmp_path / "bin"
    b.mkdir()
    tools = {
        "ldconfig": "#!/bin/sh\nexit 0\n",                                   # finds no libusb
        "apt-get": f"#!/bin/sh\necho \"$@\" >> {tmp_path}/apt.log\nexit 0\n",
        "id": f"#!/bin/sh\necho {uid}\n",
    }
    for name, text in tools.items():
        p = b / name
        p.write_text(text)
        p.chmod(p.stat().st_mode | stat.S_IEXEC)
    return b


def _run(tmp_path, uid):
    env = dict(os.environ, PATH=f"{_fake_bin(tmp_path, uid)}:{os.environ['PATH']}")
    return subprocess.run(["bash", str(ROOT / "scripts/setup.sh")], capture_output=True, text=True, env=env)


def test_root_installs_libusb_with_apt(tmp_path):
    r = _run(tmp_path, 0)
    assert r.returncode == 0, r.stderr
    log = (tmp_path / "apt.log").read_text().splitlines()
    assert log[0].startswith("update") and log[1].split()[-1] == "libusb-1.0-0"
    assert "installing Debian package libusb-1.0-0" in r.stdout


def test_without_root_it_says_which_package(tmp_path):
    r = _run(tmp_path, 1000)
    assert r.returncode == 2 and not (tmp_path / "apt.log").exists()
    assert r.stderr.count("\n") == 1 and "libusb-1.0-0" in r.stderr and "apt-get install" in r.stderr
