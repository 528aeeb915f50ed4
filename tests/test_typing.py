"""The public surface is typed: ``mypy --strict`` on the modules ``wmr_sense`` exports from
(their imports are followed silently: the check is of what the public modules declare)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PUBLIC = ["wmr_sense/__init__.py", "wmr_sense/api.py", "wmr_sense/sensing.py", "wmr_sense/sim/frames.py",
          "wmr_sense/sim/loop.py", "wmr_sense/protocols.py"]


@pytest.mark.slow
def test_public_modules_pass_mypy_strict(tmp_path):
    r = subprocess.run([sys.executable, "-m", "mypy", "--strict", "--follow-imports=silent",
                        "--cache-dir", str(tmp_path / "cache"), *PUBLIC],
                       capture_output=True, text=True, cwd=ROOT, timeout=900)
    assert r.returncode == 0, r.stdout[-4000:] + r.stderr[-2000:]
    assert "Success: no issues found in 6 source files" in r.stdout
