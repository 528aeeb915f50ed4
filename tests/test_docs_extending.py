"""docs/extending.md runs as written: its sensor, estimator, controller and world-format examples
build a scenario that works (the robot reaches the goal, the filter follows it); and a package's
``wmr_sense.plugins`` entry point makes its types available to the commands."""
from __future__ import annotations

import json
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def test_extending_md_examples_run(tmp_path):
    blocks = BLOCK.findall((ROOT / "docs" / "extending.md").read_text())
    assert len(blocks) == 5
    (tmp_path / "examples.py").write_text("\n".join(blocks))
    r = subprocess.run([sys.executable, "examples.py"], capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "room 5 entities" in r.stdout                        # floor + four walls
    x, y, off = map(float, re.search(r"at \(([-\d.]+), ([-\d.]+)\); estimate off by ([\d.]+) m", r.stdout).groups())
    assert abs(x - 1.5) < 0.1 and abs(y - 1.0) < 0.1            # the goal of the reference
    assert off < 0.1                                            # three 3 cm ranges, 10 Hz
    assert "'beacon_a': 81" in r.stdout                          # 10 Hz for 8 s, both ends


def _plugin_package(tmp_path: Path, broken: bool = False) -> dict:
    """A package installed by hand into ``tmp_path``: its module and its dist-info's entry point."""
    (tmp_path / "my_lab_refs.py").write_text(textwrap.dedent("""
        import numpy as np
        from typing import Literal
        from wmr_sense.config import PositiveFloat, StrictModel
        from wmr_sense.control.references import Reference, register_reference

        class StraightSpec(StrictModel):
            type: Literal["straight_east"]
            speed_m_s: PositiveFloat = 0.2

        @register_reference
        class StraightEast(Reference):
            type_name = "straight_east"
            spec_model = StraightSpec

            def __init__(self, spec):
                self.v = spec.speed_m_s

            def derivatives(self, t):
                return (np.array([self.v * t, 0.0]), np.array([self.v, 0.0]), np.zeros(2), np.zeros(2))
        """) + ("raise RuntimeError('broken on purpose')\n" if broken else ""))
    info = tmp_path / "my_lab-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: my-lab\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[wmr_sense.plugins]\nrefs = my_lab_refs\n")
    scenario = tmp_path / "east.yaml"
    scenario.write_text(textwrap.dedent("""
        name: east
        world: open_plane
        robot: robots/diff_drive.yaml
        duration_s: 1
        controller: {type: lyapunov_tracking, rate_hz: 20}
        reference: {type: straight_east, speed_m_s: 0.3}
        """))
    return {"PYTHONPATH": str(tmp_path)}


def _wmr(tmp_path, env, *args):
    import os

    return subprocess.run([sys.executable, "-m", "wmr_sense.cli", *args], capture_output=True, text=True,
                          cwd=tmp_path, env={**os.environ, **env}, timeout=300)


@pytest.mark.slow
def test_entry_point_plugins_reach_the_commands(tmp_path):
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    env = _plugin_package(pkg)
    r = _wmr(tmp_path, env, "run", str(pkg / "east.yaml"), "--no-plots", "--quiet", "--out", "east_out")
    assert r.returncode == 0, r.stderr
    summary = json.loads((tmp_path / "east_out" / "summary.json").read_text())
    assert summary["completed"] and summary["sim_time_s"] == 1.0
    r = _wmr(tmp_path, {}, "validate", str(pkg / "east.yaml"))     # without the package: not known
    assert r.returncode == 2 and "unknown reference type 'straight_east'" in r.stderr


@pytest.mark.slow
def test_a_broken_plugin_is_one_line(tmp_path):
    env = _plugin_package(tmp_path, broken=True)
    r = _wmr(tmp_path, env, "validate", "east.yaml")
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "my_lab_refs" in lines[0] and "broken on purpose" in lines[0], r.stderr
