"""Saving the camera frames of a run: every ``every``-th measurement of each camera sensor is
rendered and written to ``<out_dir>/frames/<sensor>/<time_ns>.png`` and, if a rerun recording
stream is given, logged as ``camera/<sensor>`` at the measurement time."""
from __future__ import annotations

from pathlib import Path

import cv2

from .sensor import CameraSensor


class CameraFrameRecorder:
    def __init__(self, out_dir: str | Path, every: int = 1, rerun_stream=None):
        if every < 1:
            raise ValueError("every must be >= 1")
        self.out = Path(out_dir) / "frames"
        self.every = int(every)
        self.rr = rerun_stream
        self._count: dict[str, int] = {}

    def __call__(self, name: str, sensor, truth, world) -> None:
        """Call after ``sensor.measure(truth, world, rng)``; non-camera sensors are ignored."""
        if not isinstance(sensor, CameraSensor):
            return
        k = self._count.get(name, 0)
        self._count[name] = k + 1
        if k % self.every:
            return
        image = sensor.render(truth, world).image
        folder = self.out / name
        folder.mkdir(parents=True, exist_ok=True)
        cv2.imwrite(str(folder / f"{int(round(truth.t * 1e9)):013d}.png"), image[:, :, ::-1])
        if self.rr is not None:
            import rerun as rr

            rr.set_time_seconds("sim_time", float(truth.t), recording=self.rr)
            rr.log(f"camera/{name}", rr.Image(image), recording=self.rr)
