"""Saving the camera frames of a run: every ``every``-th measurement of each camera sensor is
rendered and written to ``<out_dir>/frames/<sensor>/<time_ns>.png`` and, with ``rerun_path``,
logged as ``world/robot/<sensor>/image`` (the camera's entity in the run's ``recording.rrd``,
which carries its mount frame and, for a perspective camera, its Pinhole) on the ``sim_time``
timeline of a rerun recording (give it the run's recording id and the viewer merges the two)."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import cv2

from .sensor import CameraSensor


class CameraFrameRecorder:
    def __init__(self, out_dir: str | Path, every: int = 1, rerun_path: Optional[str | Path] = None,
                 recording_id: str = "wmr_sense"):
        if every < 1:
            raise ValueError("every must be >= 1")
        self.out = Path(out_dir) / "frames"
        self.every = int(every)
        self._rr_path = None if rerun_path is None else Path(rerun_path)
        self._rr_id = recording_id
        self._rec = None
        self._count: dict[str, int] = {}
        self.written = 0

    def __call__(self, name: str, sensor, truth, world) -> None:
        """Call after ``sensor.measure(truth, world, rng)``; non-camera sensors are ignored.
        Rendering draws no random numbers, so recording does not change a run."""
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
        self.written += 1
        if self._rr_path is not None:
            import rerun as rr

            if self._rec is None:
                self._rec = rr.RecordingStream("wmr_sense", recording_id=self._rr_id)
                self._rec.save(str(self._rr_path))
            self._rec.set_time("sim_time", duration=float(truth.t))
            self._rec.log(f"world/robot/{name}/image", rr.Image(image))     # under the camera's mount frame

    def attach(self, sensors: dict) -> None:
        """Wrap the ``measure`` of every camera in ``sensors`` (name -> Sensor) so that each
        measurement also records its frame; no change to the simulation loop is needed."""
        for name, sensor in sensors.items():
            if not isinstance(sensor, CameraSensor):
                continue
            inner = sensor.measure

            def measure(truth, world, rng, _inner=inner, _name=name, _sensor=sensor):
                m = _inner(truth, world, rng)
                self(_name, _sensor, truth, world)
                return m

            sensor.measure = measure

    def close(self) -> None:
        if self._rec is not None:
            self._rec.flush()
            self._rec = None
