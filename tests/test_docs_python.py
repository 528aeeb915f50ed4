"""The code blocks of docs/python.md run as written, in order, in an empty folder (a user's
first session): a change of the interface that breaks an example fails here."""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def python_blocks(doc: Path) -> list[str]:
    return BLOCK.findall(doc.read_text())


def test_python_md_examples_run(tmp_path):
    blocks = python_blocks(ROOT / "docs" / "python.md")
    assert len(blocks) >= 5
    script = tmp_path / "examples.py"
    script.write_text("\n".join(blocks))
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    out = r.stdout
    assert "default office" in out and "completed: True" in out
    assert "default.yaml:controller.K_x:" in out
    assert "True 4.0 []" in out                      # done, the end time, no events
    assert "m m rad rad/s" in out
    assert (tmp_path / "run_default" / "summary.json").is_file()
