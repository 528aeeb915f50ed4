"""Sensor frames: the body frame is built once per truth and pose, and follows a changed pose."""
from __future__ import annotations

import numpy as np

from wmr_sense.sensors.base import MountSpec, Sensor, Truth


def test_sensor_frames_follow_the_truth():
    a = Sensor("a", None, MountSpec(xyz=(0.2, 0.1, 0.3), rpy_deg=(0.0, 10.0, 30.0)))
    b = Sensor("b", None, MountSpec(xyz=(-0.1, 0.0, 0.5)))
    tr = Truth(0.0, np.array([1.0, 2.0, 0.3]), np.zeros(3), np.zeros(2), np.zeros(2))
    for s in (a, b, a):
        assert np.array_equal(s.sensor_tf(tr), tr.body_tf() @ s.mount_tf)
    tr.state[2] = -0.0                             # the same truth moved (even by a zero's sign)
    assert np.array_equal(a.sensor_tf(tr), tr.body_tf() @ a.mount_tf)
    assert np.signbit(a.sensor_tf(tr)[1, 0]) == np.signbit(tr.body_tf()[1, 0])
    other = Truth(0.0, np.array([5.0, -1.0, 2.0]), np.zeros(3), np.zeros(2), np.zeros(2))
    assert np.array_equal(b.sensor_tf(other), other.body_tf() @ b.mount_tf)

