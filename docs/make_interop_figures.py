"""Redraw docs/img/interop_bag.png: a Gazebo SDF world imported, a URDF robot imported, a run in that
world written as an MCAP bag, and the figure drawn from the bag's messages alone (rosbags).

    python docs/make_interop_figures.py [--keep DIR]

The test assets under tests/assets/ are the sources (written for this project).
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

SCENARIO = """name: interop_demo
description: the imported diffbot in the imported Gazebo test room
world: world/world.yaml
robot: diffbot.yaml
start_pose: [-0.5, -1.0, 0.0]
duration_s: 20
seed: 1
log_rate_hz: 10
feedback: truth
sensors:
  encoders: {{spec: {root}/sensors/encoders_pioneer.yaml}}
  gyro: {{spec: {root}/sensors/gyro_mems.yaml, mount: {{frame: imu_link}}}}
  compass: {{spec: {root}/sensors/compass_digital.yaml, mount: {{frame: imu_link}}}}
  gps: {{spec: {root}/sensors/gps_differential.yaml, mount: {{frame: imu_link}}}}
  scan: {{spec: {root}/sensors/laser_sick_lms200.yaml, mount: {{frame: base_scan}}, overrides: {{fov_deg: 360, rate_hz: 5}}}}
estimator: {root}/estimators/ekf_odometry_gyro_compass_gps.yaml
controller: {{type: lyapunov_tracking, rate_hz: 20, K_x: 1.0, K_phi: 3.0}}
reference: {{type: circle, center: [-0.5, 0.0], radius_m: 1.0, speed_m_s: 0.3}}
"""


def bag_figure(bag: Path, out: Path) -> None:
    """Trajectories from /odom and /ground_truth, and the laser's points from /scan/scan placed
    by the true pose at each scan's stamp and the mount in /tf_static, drawn from the bag only."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    def yaw(q):
        return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y ** 2 + q.z ** 2))

    odom, truth, scans, mount = [], [], [], None
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
        for conn, t, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.topic == "/tf_static":
                mount = {tf.child_frame_id: tf.transform for tf in msg.transforms}["scan"]
            elif conn.topic == "/odom":
                p = msg.pose.pose
                odom.append((t, p.position.x, p.position.y, yaw(p.orientation)))
            elif conn.topic == "/ground_truth":
                p = msg.pose.pose
                truth.append((t, p.position.x, p.position.y, yaw(p.orientation)))
            elif conn.topic == "/scan/scan":
                a = msg.angle_min + msg.angle_increment * np.arange(len(msg.ranges))
                scans.append((t, a, np.asarray(msg.ranges)))
    odom = np.array(odom)
    truth = np.array(truth)
    fig, ax = plt.subplots(figsize=(7.0, 6.0))
    pts = []
    for t, a, r in scans[::2]:
        k = int(np.argmin(np.abs(truth[:, 0] - t)))             # the true pose at the scan's stamp
        _, x, y, phi = truth[k]
        ok = np.isfinite(r)
        sx = x + math.cos(phi) * mount.translation.x - math.sin(phi) * mount.translation.y
        sy = y + math.sin(phi) * mount.translation.x + math.cos(phi) * mount.translation.y
        th = phi + yaw(mount.rotation) + a[ok]
        pts.append(np.column_stack([sx + r[ok] * np.cos(th), sy + r[ok] * np.sin(th)]))
    pts = np.concatenate(pts)
    ax.scatter(pts[:, 0], pts[:, 1], s=0.3, c="0.35", label="/scan/scan points (placed by /ground_truth and /tf_static)")
    ax.plot(truth[:, 1], truth[:, 2], "k-", lw=1.5, label="/ground_truth")
    ax.plot(odom[:, 1], odom[:, 2], "C1--", lw=1.5, label="/odom (EKF estimate)")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    ax.set_xlim(-6, 6)
    ax.set_ylim(-7, 5)
    ax.legend(loc="lower right", fontsize=8)
    ax.set_title("imported Gazebo test room, imported URDF robot: drawn from run.mcap")
    fig.tight_layout()
    from wmr_sense.outputs import figure_png, write_png
    write_png(out, figure_png(fig, dpi=110), "figure")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--keep", help="keep the imported world, robot, run and bag in this folder")
    args = ap.parse_args()
    from wmr_sense.cli import main as cli

    work = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="wmr-interop-"))
    work.mkdir(parents=True, exist_ok=True)
    os.environ["GAZEBO_MODEL_PATH"] = str(ROOT / "tests/assets/gazebo/models")
    steps = [["import-world", str(ROOT / "tests/assets/gazebo/worlds/test_room.world"), "--out", str(work / "world")],
             ["import-robot", str(ROOT / "tests/assets/urdf/diffbot.urdf"), "--out", str(work / "diffbot.yaml")]]
    for argv in steps:
        if cli(argv) != 0:
            return 1
    (work / "scenario.yaml").write_text(SCENARIO.format(root=ROOT))
    if cli(["run", str(work / "scenario.yaml"), "--out", str(work / "run"), "--no-plots", "--quiet",
            "--bag", str(work / "run.mcap")]) != 0:
        return 1
    bag_figure(work / "run.mcap", ROOT / "docs/img/interop_bag.png")
    print(f"wrote {ROOT / 'docs/img/interop_bag.png'} (work folder {work})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
