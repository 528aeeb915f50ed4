"""A run as a ROS 2 bag (MCAP or sqlite3 storage) of standard messages, written with ``rosbags``
(pure Python, no ROS installation).

Frames (REP-103/105): ``map`` (the world frame) -> ``odom`` (identity: the estimate is global)
-> ``base_link`` (the estimate) -> one frame per sensor, named after it (a sonar array: one per
transducer, ``NAME_I``).  Topics:

======================  ===========================  ===================================================
topic                   type                         from
======================  ===========================  ===================================================
/tf_static              tf2_msgs/TFMessage           map->odom, base_link->each sensor (mount poses)
/tf                     tf2_msgs/TFMessage           odom->base_link at every log tick (the estimate)
/odom                   nav_msgs/Odometry            the estimate, pose covariance (x, y, yaw), twist
/ground_truth           nav_msgs/Odometry            the true pose (frame map), twist
/NAME/scan              sensor_msgs/LaserScan        laser scanners; invalid beams +inf (REP-117)
/NAME/range             sensor_msgs/Range            sonar (ULTRASOUND), IR (INFRARED); no echo +inf
/NAME/I/range           sensor_msgs/Range            each fired transducer I of a sonar array
/NAME/imu               sensor_msgs/Imu              gyros (angular velocity z); compasses (orientation)
/NAME/fix               sensor_msgs/NavSatFix        GPS with its reported covariance
/NAME/joint_states      sensor_msgs/JointState       wheel encoders: angles (rad) from the counts
/NAME/image             sensor_msgs/Image            cameras, for the frames a run saved (rgb8)
======================  ===========================  ===================================================

Stamps are simulated time from 0 (``sec``/``nanosec``); the bag's record time equals the stamp.
Sensor types without a standard message (beacons, landmark and bearing lists) are listed by
:func:`write_bag` as not exported.
"""
from __future__ import annotations

import math
import shutil
import tempfile
from pathlib import Path

import numpy as np

from .. import __version__
from .run_folder import RunFolder

RANGE_TYPES = {"sonar": "ULTRASOUND", "sonar_array": "ULTRASOUND", "ir_phase": "INFRARED",
               "ir_triangulation": "INFRARED"}
EXPORTED = {"laser_scanner", "gyro", "compass", "gps", "wheel_encoders", "pinhole_camera", "omni_camera", *RANGE_TYPES}
GPS_VERTICAL_VARIANCE_M2 = 1.0e6      # altitude is not measured (NaN): a variance that says so


def _quat_yaw(yaw: float):
    return 0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)


def _quat_rpy(r: float, p: float, y: float):
    cr, sr, cp, sp, cy, sy = (math.cos(r / 2), math.sin(r / 2), math.cos(p / 2), math.sin(p / 2),
                              math.cos(y / 2), math.sin(y / 2))
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy)


def stamp_ns(t: float) -> int:
    return int(round(t * 1e9))


class _Messages:
    """Builders of the typestore's message classes."""

    def __init__(self):
        from rosbags.typesys import Stores, get_typestore

        self.ts = get_typestore(Stores.ROS2_HUMBLE)
        self.T = self.ts.types

    def header(self, t: float, frame: str):
        ns = stamp_ns(t)
        return self.T["std_msgs/msg/Header"](stamp=self.T["builtin_interfaces/msg/Time"](sec=ns // 10**9,
                                                                                       nanosec=ns % 10**9),
                                             frame_id=frame)

    def vec(self, x=0.0, y=0.0, z=0.0):
        return self.T["geometry_msgs/msg/Vector3"](x=float(x), y=float(y), z=float(z))

    def quat(self, q):
        return self.T["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3])

    def transform(self, t, parent, child, xyz, q):
        T = self.T
        return T["geometry_msgs/msg/TransformStamped"](
            header=self.header(t, parent), child_frame_id=child,
            transform=T["geometry_msgs/msg/Transform"](translation=self.vec(*xyz), rotation=self.quat(q)))

    def odometry(self, t, frame, child, x, y, yaw, cov3, v, w):
        T = self.T
        cov = np.zeros((6, 6))
        idx = [0, 1, 5]
        cov[np.ix_(idx, idx)] = cov3
        pose = T["geometry_msgs/msg/PoseWithCovariance"](
            pose=T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=0.0),
                                             orientation=self.quat(_quat_yaw(yaw))),
            covariance=cov.ravel())
        twist = T["geometry_msgs/msg/TwistWithCovariance"](
            twist=T["geometry_msgs/msg/Twist"](linear=self.vec(v), angular=self.vec(0.0, 0.0, w)),
            covariance=np.zeros(36))
        return T["nav_msgs/msg/Odometry"](header=self.header(t, frame), child_frame_id=child, pose=pose, twist=twist)


def _body_twist(t, x, y, yaw):
    """Forward speed and yaw rate from the poses (central differences; one-sided at the ends)."""
    if len(t) < 2:
        return np.zeros(len(t)), np.zeros(len(t))
    dx, dy = np.gradient(x, t), np.gradient(y, t)
    w = np.gradient(np.unwrap(yaw), t)
    return dx * np.cos(yaw) + dy * np.sin(yaw), w


def sensor_frames(name: str, desc: dict) -> list[tuple[str, tuple, tuple]]:
    """(frame, xyz, quaternion) of each frame of a sensor in base_link."""
    m = desc["mount"]
    rpy = tuple(math.radians(a) for a in m["rpy_deg"])
    frames = [(name, tuple(m["xyz"]), _quat_rpy(*rpy))]
    if desc["type"] == "sonar_array":
        from ..geometry import rpy_of, se3

        base = se3(m["xyz"], rpy)
        for i, tr in enumerate(desc["transducers"]):
            tf = base @ se3(tr["xyz"], (0.0, 0.0, tr["yaw_rad"]))
            frames.append((f"{name}_{i}", tuple(tf[:3, 3]), _quat_rpy(*rpy_of(tf[:3, :3]))))
    return frames


class _Bag:
    """An open rosbags writer with one connection per topic."""

    def __init__(self, writer, msgs: _Messages):
        self.w, self.m, self.conns = writer, msgs, {}

    def put(self, topic: str, t: float, msg) -> None:
        conn = self.conns.get(topic)
        if conn is None:
            conn = self.conns[topic] = self.w.add_connection(topic, msg.__msgtype__, typestore=self.m.ts)
        self.w.write(conn, stamp_ns(t), self.m.ts.serialize_cdr(msg, msg.__msgtype__))


def write_bag(run: RunFolder, path: Path, storage: str = "mcap") -> dict:
    """Write ``run`` as a rosbag2 folder at ``path`` (which must not exist) with ``storage``
    'mcap' or 'sqlite3'.  Returns {topic: message count} and the sensors not exported."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    msgs = _Messages()
    writer = Writer(path, version=9, storage_plugin=plugin)
    writer.set_custom_data("software", f"wmr-sense {__version__}")
    writer.set_custom_data("scenario", str(run.summary.get("scenario", "")))
    writer.set_custom_data("seed", str(run.summary.get("seed", "")))
    writer.open()
    bag = _Bag(writer, msgs)
    skipped = []
    try:
        _write_frames(bag, run)
        _write_poses(bag, run)
        for name, desc in run.sensors.items():
            if desc["type"] not in EXPORTED:
                skipped.append(f"{name} ({desc['type']})")
                continue
            _write_sensor(bag, run, name, desc)
    finally:
        writer.close()
    counts = {c.topic: writer.counts[c.id] for c in writer.connections}
    return {"topics": counts, "not_exported": skipped}


def _write_frames(bag: _Bag, run: RunFolder) -> None:
    m = bag.m
    tfs = [m.transform(0.0, "map", "odom", (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))]
    for name, desc in run.sensors.items():
        for frame, xyz, q in sensor_frames(name, desc):
            tfs.append(m.transform(0.0, "base_link", frame, xyz, q))
    bag.put("/tf_static", 0.0, m.T["tf2_msgs/msg/TFMessage"](transforms=tfs))


def _write_poses(bag: _Bag, run: RunFolder) -> None:
    m, s = bag.m, run.signals
    t = s["time_s"]
    from ..sim.log import COV_COLUMNS, COV_TERMS

    tx, ty, tphi = s["true_x"], s["true_y"], s["true_phi"]
    tv, tw = _body_twist(t, tx, ty, tphi)
    ex, ey, ephi = s["est_x"], s["est_y"], s["est_phi"]
    has_est = np.isfinite(ex) & np.isfinite(ey) & np.isfinite(ephi)
    ev, ew = _body_twist(t, np.where(has_est, ex, 0.0), np.where(has_est, ey, 0.0), np.where(has_est, ephi, 0.0))
    cov = np.zeros((len(t), 3, 3))
    for (i, j), col in zip(COV_TERMS, COV_COLUMNS):
        cov[:, i, j] = cov[:, j, i] = np.nan_to_num(s[col])
    for k in range(len(t)):
        bag.put("/ground_truth", t[k], m.odometry(t[k], "map", "base_link", tx[k], ty[k], tphi[k], np.zeros((3, 3)),
                                                  tv[k], tw[k]))
        if has_est[k]:
            bag.put("/odom", t[k], m.odometry(t[k], "odom", "base_link", ex[k], ey[k], ephi[k], cov[k], ev[k], ew[k]))
            bag.put("/tf", t[k], m.T["tf2_msgs/msg/TFMessage"](transforms=[
                m.transform(t[k], "odom", "base_link", (ex[k], ey[k], 0.0), _quat_yaw(ephi[k]))]))


def _range_msg(m: _Messages, t, frame, kind, fov, lo, hi, r):
    R = m.T["sensor_msgs/msg/Range"]
    return R(header=m.header(t, frame), radiation_type=getattr(R, kind), field_of_view=float(fov),
             min_range=float(lo), max_range=float(hi), range=float(r))


def _write_sensor(bag: _Bag, run: RunFolder, name: str, desc: dict) -> None:
    m, kind = bag.m, desc["type"]
    T = m.T
    for r in run.readings(name):
        t, v, ok = r["time_s"], r["value"], r["valid"]
        if kind == "laser_scanner":
            a = np.asarray(desc["beam_angles_rad"])
            beam_ok = np.asarray(r["extra"].get("beam_valid", [ok] * len(a)), dtype=bool)
            inc = float(a[1] - a[0]) if len(a) > 1 else 0.0
            ranges = np.where(beam_ok & np.isfinite(v), v, np.inf).astype(np.float32)
            bag.put(f"/{name}/scan", t, T["sensor_msgs/msg/LaserScan"](
                header=m.header(t, name), angle_min=float(a[0]), angle_max=float(a[-1]), angle_increment=inc,
                time_increment=float(desc["scan_period_s"]) * abs(inc) / (2 * math.pi),
                scan_time=1.0 / desc["rate_hz"], range_min=float(desc["range_m"][0]),
                range_max=float(desc["range_m"][1]), ranges=ranges, intensities=np.zeros(0, np.float32)))
        elif kind == "sonar_array":
            beam_ok = np.asarray(r["extra"]["beam_valid"], dtype=bool)
            for i in r["extra"]["fired"]:
                rng = float(v[i]) if beam_ok[i] else math.inf
                bag.put(f"/{name}/{i}/range", t, _range_msg(m, t, f"{name}_{i}", "ULTRASOUND", desc["field_of_view_rad"],
                                                            *desc["range_m"], rng))
        elif kind in RANGE_TYPES:
            rng = float(v) if ok and np.isfinite(v) else math.inf
            bag.put(f"/{name}/range", t, _range_msg(m, t, name, RANGE_TYPES[kind], desc["field_of_view_rad"],
                                                    *desc["range_m"], rng))
        elif kind == "gyro" and ok:
            rate = float(np.ravel(v)[0])
            bag.put(f"/{name}/imu", t, T["sensor_msgs/msg/Imu"](
                header=m.header(t, name), orientation=m.quat((0.0, 0.0, 0.0, 1.0)),
                orientation_covariance=np.array([-1.0] + [0.0] * 8),        # REP-145: not provided
                angular_velocity=m.vec(0.0, 0.0, rate), angular_velocity_covariance=np.zeros(9),
                linear_acceleration=m.vec(), linear_acceleration_covariance=np.array([-1.0] + [0.0] * 8)))
        elif kind == "compass" and ok:
            bag.put(f"/{name}/imu", t, T["sensor_msgs/msg/Imu"](
                header=m.header(t, name), orientation=m.quat(_quat_yaw(float(v))), orientation_covariance=np.zeros(9),
                angular_velocity=m.vec(), angular_velocity_covariance=np.array([-1.0] + [0.0] * 8),
                linear_acceleration=m.vec(), linear_acceleration_covariance=np.array([-1.0] + [0.0] * 8)))
        elif kind == "gps":
            _write_fix(bag, name, r)
        elif kind == "wheel_encoders" and ok:
            names = list(r["extra"].get("wheel_names") or [f"wheel_{i}" for i in range(np.size(v))])
            angles = np.ravel(v) * 2.0 * math.pi / float(r["extra"].get("counts_per_rev") or desc["counts_per_rev"])
            bag.put(f"/{name}/joint_states", t, T["sensor_msgs/msg/JointState"](
                header=m.header(t, "base_link"), name=names, position=angles.astype(float),
                velocity=np.zeros(0), effort=np.zeros(0)))
    if kind in ("pinhole_camera", "omni_camera"):
        _write_images(bag, run, name)


def _write_fix(bag: _Bag, name: str, r: dict) -> None:
    m = bag.m
    T = m.T
    ex, ok = r["extra"], r["valid"]
    Status, Fix = T["sensor_msgs/msg/NavSatStatus"], T["sensor_msgs/msg/NavSatFix"]
    cov = np.zeros((3, 3))
    c2 = r["cov"] if r["cov"] is not None else ex.get("cov_m2")
    if c2 is not None:
        cov[:2, :2] = np.asarray(c2, dtype=float).reshape(2, 2)
    cov[2, 2] = GPS_VERTICAL_VARIANCE_M2
    lat = ex.get("lat_deg") if ok else None
    lon = ex.get("lon_deg") if ok else None
    bag.put(f"/{name}/fix", r["time_s"], Fix(
        header=m.header(r["time_s"], name),
        status=Status(status=Status.STATUS_FIX if ok else Status.STATUS_NO_FIX, service=Status.SERVICE_GPS),
        latitude=float("nan") if lat is None else float(lat), longitude=float("nan") if lon is None else float(lon),
        altitude=float("nan"), position_covariance=cov.ravel(),
        position_covariance_type=Fix.COVARIANCE_TYPE_KNOWN if c2 is not None else Fix.COVARIANCE_TYPE_UNKNOWN))


def _write_images(bag: _Bag, run: RunFolder, name: str) -> None:
    import cv2

    folder = run.path / "frames" / name
    if not folder.is_dir():
        return
    for png in sorted(folder.glob("*.png")):
        if not png.stem.isdigit():
            continue
        image = cv2.imread(str(png), cv2.IMREAD_COLOR)
        if image is None:
            continue
        rgb = np.ascontiguousarray(image[:, :, ::-1])
        t = int(png.stem) / 1e9
        h, w = rgb.shape[:2]
        bag.put(f"/{name}/image", t, bag.m.T["sensor_msgs/msg/Image"](
            header=bag.m.header(t, name), height=h, width=w, encoding="rgb8", is_bigendian=0, step=3 * w,
            data=rgb.ravel()))


def write_bag_file(run: RunFolder, tmp_folder: Path, storage: str) -> tuple[Path, dict]:
    """The bag written inside ``tmp_folder``; returns (the .mcap file or the rosbag2 folder, report)."""
    bag_dir = tmp_folder / "bag"
    report = write_bag(run, bag_dir, storage)
    if storage == "mcap":
        return bag_dir / "bag.mcap", report
    return bag_dir, report


def scratch_folder(near: Path) -> Path:
    """A private temporary folder beside ``near`` (same file system, so the result is renamed)."""
    return Path(tempfile.mkdtemp(prefix=".wmr-sense-bag-", dir=near.parent))


def remove_scratch(folder: Path) -> None:
    shutil.rmtree(folder, ignore_errors=True)
