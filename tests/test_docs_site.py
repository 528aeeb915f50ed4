"""The documentation site builds with warnings as errors (a broken link, a missing image, a
docstring mkdocstrings cannot read all fail), and its API reference holds the public interface."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.slow
def test_mkdocs_site_builds_strict_with_the_api_reference(tmp_path):
    r = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
                       capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert r.returncode == 0, r.stderr[-4000:]
    page = (tmp_path / "site" / "reference" / "index.html").read_text()
    for name in ("load_scenario", "load_sensor", "sense", "Simulation", "step", "until_s", "signals",
                 "measurements", "MeasurementModel", "register_reference", "load_plugins"):
        assert name in page, name
    assert (tmp_path / "site" / "python" / "index.html").is_file()
    assert (tmp_path / "site" / "extending" / "index.html").is_file()
