"""Regenerate the example figures of docs/outputs.md and docs/studies.md (docs/img/plots_*.png)
with the commands themselves, so the pictures are what a user gets.

    python docs/make_plot_images.py            # a few minutes; writes into a temporary folder first
"""
from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from wmr_sense.cli import main
from wmr_sense.config import PROJECT_ROOT

OUT = PROJECT_ROOT / "docs" / "img"
S = PROJECT_ROOT / "scenarios"


def run(argv: list[str]) -> None:
    print("wmr-sense", " ".join(argv), flush=True)
    if main(argv) != 0:
        raise SystemExit(f"failed: {argv}")


def keep(src: Path, name: str) -> None:
    dst = OUT / f"plots_{name}.png"
    shutil.copyfile(src, dst)
    print(f"{dst.relative_to(PROJECT_ROOT)}  {dst.stat().st_size // 1024} KB")


def main_() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp)
        run(["run", str(S / "estimation_office.yaml"), "--duration", "30", "--out", str(t / "run"), "--quiet"])
        for name in ("trajectory", "errors", "estimate_trajectory", "estimate_errors", "estimate_consistency"):
            keep(t / "run" / f"{name}.png", name)
        run(["compare", str(S / "book" / "t4_polar_parking_odometry.yaml"), "--controllers",
             str(S / "book" / "compare" / "parking.yaml"), "--duration", "6", "--out", str(t / "cmp"), "--quiet"])
        keep(t / "cmp" / "comparison.png", "comparison")
        keep(t / "cmp" / "comparison_errors.png", "comparison_errors")
        run(["sense", str(S / "range_sensors_office.yaml"), "--at", "2,2,30", "--plot", str(t / "sense.png"), "--quiet"])
        keep(t / "sense.png", "sense")
        run(["gps-map", "campus", "--spacing", "2", "--out", str(t / "gps.png"), "--quiet"])
        keep(t / "gps.png", "gps_map")
        run(["render", str(S / "omni_office.yaml"), "--at", "15,3,20", "--out", str(t / "omni.png"),
             "--depth-out", str(t / "depth.png"), "--quiet"])
        keep(t / "depth.preview.png", "depth_preview")
        run(["study", str(PROJECT_ROOT / "studies" / "lyapunov_gains.yaml"), "--out", str(t / "gains"), "--quiet"])
        keep(t / "gains" / "plots" / "tracking_rms_m_vs_controller_K_x.png", "study_vs_gain")
        keep(t / "gains" / "plots" / "tracking_rms_m_heatmap.png", "study_heatmap")
        run(["study", str(PROJECT_ROOT / "studies" / "gyro_grade.yaml"), "--out", str(t / "gyro"), "--quiet"])
        keep(t / "gyro" / "plots" / "heading_rmse_rad_vs_sensors_gyro_spec.png", "study_bootstrap_ci")


if __name__ == "__main__":
    main_()
