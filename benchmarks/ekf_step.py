"""EKF localization step: wmr-sense's EKF against a bare-numpy EKF and Robotics Toolbox's EKF.

The problem (the same for all three): a differential-drive pose [x, y, phi], one odometry
prediction and one range-bearing landmark update per step (Robotics Toolbox's
``EKF(robot=(Bicycle, V), sensor=(RangeBearingSensor, W))`` localization with a landmark map).

    python benchmarks/ekf_step.py [--steps N] [--repeats N] [--rtb-python /path/to/venv/bin/python]

Baseline and wmr-sense alternate ``--repeats`` times; medians, with the steal share and load.

Robotics Toolbox is *not* a dependency: install ``roboticstoolbox-python`` into a throwaway virtual
environment and pass its interpreter with ``--rtb-python``.  Its figure is the time per step of
``EKF.run`` (which also steps its own vehicle and sensor - the design wmr-sense avoids), measured
in that interpreter; all figures are printed as ratios to the bare-numpy baseline of this run.
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))   # this tree's wmr_sense

from machine import Watch  # noqa: E402

RTB_SCRIPT = r"""
import time, json, sys, numpy as np
import roboticstoolbox as rtb
from roboticstoolbox.mobile import Bicycle, RandomPath, LandmarkMap, RangeBearingSensor, EKF
steps = int(sys.argv[1])
V = np.diag([0.02, np.radians(0.5)]) ** 2
robot = Bicycle(covar=V, dt=0.1, animation=None)
robot.control = RandomPath(workspace=10, seed=0)
lm = LandmarkMap(20, workspace=10, seed=0)
W = np.diag([0.1, np.radians(1)]) ** 2
sensor = RangeBearingSensor(robot=robot, map=lm, covar=W, angle=[-np.pi, np.pi], range=[0, 50], seed=0, animate=False)
P0 = np.diag([0.005, 0.005, 0.001] ) ** 2
ekf = EKF(robot=(robot, V), P0=P0, sensor=(sensor, W), animate=False)
t0 = time.perf_counter()
ekf.run(T=steps * 0.1)
dt = time.perf_counter() - t0
print(json.dumps({"s_per_step": dt / steps, "version": rtb.__version__}))
"""


def bare_numpy(steps: int) -> float:
    """The same arithmetic with nothing around it: the baseline."""
    rng = np.random.default_rng(0)
    x, P = np.zeros(3), np.eye(3) * 1e-3
    Qu, R = np.diag([1e-4, 1e-5, 1e-4]), np.diag([0.01, 3e-4])
    lm = np.array([5.0, 3.0])
    t0 = time.perf_counter()
    for _ in range(steps):
        dx, dphi = 0.05, 0.01
        m = x[2] + 0.5 * dphi
        c, s = np.cos(m), np.sin(m)
        F = np.array([[1, 0, -s * dx], [0, 1, c * dx], [0, 0, 1.0]])
        G = np.array([[c, -s, -0.5 * s * dx], [s, c, 0.5 * c * dx], [0, 0, 1.0]])
        x = x + [c * dx, s * dx, dphi]
        P = F @ P @ F.T + G @ Qu @ G.T
        d = lm - x[:2]
        q = d @ d
        r = np.sqrt(q)
        zhat = np.array([r, np.arctan2(d[1], d[0]) - x[2]])
        H = np.array([[-d[0] / r, -d[1] / r, 0], [d[1] / q, -d[0] / q, -1.0]])
        z = zhat + rng.normal(size=2) * [0.1, 0.017]
        S = H @ P @ H.T + R
        K = P @ H.T @ np.linalg.inv(S)
        nu = z - zhat
        nu[1] = (nu[1] + np.pi) % (2 * np.pi) - np.pi
        x = x + K @ nu
        IKH = np.eye(3) - K @ H
        P = IKH @ P @ IKH.T + K @ R @ K.T
    return (time.perf_counter() - t0) / steps


def wmr_sense_ekf(steps: int) -> float:
    """EKFLocalizer.update(encoder increment) + update(one landmark row) per step."""
    from wmr_sense.estimators.base import make_estimator
    from wmr_sense.sensors.base import Measurement, Observation
    from wmr_sense.sensors.landmarks import RangeBearingModel
    from wmr_sense.belief import Belief

    class Encoders:
        def odometry_increment(self, m):
            return m.value

    model = RangeBearingModel([5.0, 3.0], (0.0, 0.0), 0.0, 0.1, np.radians(1.0))

    class Landmarks:
        def observe(self, m, world):
            return Observation([(np.asarray(m.value, float).reshape(-1, 3)[0, :2], model)], (0,), gate_parts=True)

    est = make_estimator({"type": "ekf", "prediction": {"source": "encoders", "sensor": "enc"}, "updates": ["lm"]},
                         None, {"enc": Encoders(), "lm": Landmarks()}, None, Belief(0.0, np.zeros(3)), "<bench>")
    rng = np.random.default_rng(0)
    inc = np.array([0.05, 0.0, 0.01])
    msgs = []
    x = np.zeros(3)
    from wmr_sense.kinematics import odometry_step
    for k in range(steps):
        x = odometry_step(x, inc)
        z = model.h(x) + rng.normal(size=2) * [0.1, 0.017]
        msgs.append((Measurement("enc", 0.1 * k, inc, True, "m"),
                     Measurement("lm", 0.1 * k, np.array([[z[0], z[1], 0.0]]), True, "m, rad, id")))
    t0 = time.perf_counter()
    for enc, lm in msgs:
        est.update(enc)
        est.update(lm)
    return (time.perf_counter() - t0) / steps


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--rtb-python", default=None, help="interpreter of a venv with roboticstoolbox-python")
    a = ap.parse_args()
    bases, ratios = [], []
    with Watch() as watch:
        for _ in range(a.repeats):
            bases.append(bare_numpy(a.steps))
            ratios.append(wmr_sense_ekf(a.steps) / bases[-1])
    base = statistics.median(bases)
    ours = statistics.median(ratios) * base
    print(f"median of {a.repeats} alternating rounds of {a.steps} steps; {watch}")
    print(f"bare numpy EKF step      {base * 1e6:9.1f} us   1.00x")
    print(f"wmr-sense EKFLocalizer   {ours * 1e6:9.1f} us   {ours / base:5.2f}x (median of the per-round ratios)")
    if a.rtb_python:
        out = subprocess.run([a.rtb_python, "-c", RTB_SCRIPT, str(a.steps)], capture_output=True, text=True)
        if out.returncode != 0:
            print("robotics toolbox run failed:", out.stderr.strip().splitlines()[-1:] or out.returncode)
            return 1
        rtb = json.loads(out.stdout.strip().splitlines()[-1])
        print(f"RTB {rtb['version']} EKF.run step {rtb['s_per_step'] * 1e6:9.1f} us   {rtb['s_per_step'] / base:5.2f}x"
              "   (includes its own vehicle + sensor simulation)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
