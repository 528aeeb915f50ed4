"""Build hook: the wheel carries the shipped data as the package data ``wmr_sense/data``.

The repository's top-level ``worlds/``, ``robots/``, ``sensors/``, ``estimators/``, ``scenarios/``
and ``studies/`` stay the one source: ``build_py`` copies them into the built package (only the
data files: YAML and mesh assets), and the code finds them through ``importlib.resources``
(``wmr_sense.config.PROJECT_ROOT``).  An editable install copies nothing and reads the checkout.
All other metadata is in pyproject.toml.
"""
from __future__ import annotations

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent
SHIPPED_FOLDERS = ("worlds", "robots", "sensors", "estimators", "scenarios", "studies")
DATA_SUFFIXES = {".yaml", ".ply", ".obj", ".stl", ".glb", ".png"}


class build_py_with_data(build_py):
    """``build_py`` that also copies the shipped data folders into ``wmr_sense/data``."""

    def run(self) -> None:
        super().run()
        if self.editable_mode:
            return
        target = Path(self.build_lib) / "wmr_sense" / "data"
        for folder in SHIPPED_FOLDERS:
            for src in sorted((HERE / folder).rglob("*")):
                if src.is_file() and src.suffix.lower() in DATA_SUFFIXES:
                    dst = target / src.relative_to(HERE)
                    dst.parent.mkdir(parents=True, exist_ok=True)
                    shutil.copy2(src, dst)


setup(cmdclass={"build_py": build_py_with_data})
