"""Book Example 9.1 / Sec 9.5.1: the pan-camera drive, the camera frame that turns with the pan
joint, the pose from the three bearing features (9.53) and the pan law (9.50a) (fast parts; the
closed loop through rendered images is in tests/test_vision_scenarios.py)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from wmr_sense.control.base import make_controller
from wmr_sense.robots import load_robot
from wmr_sense.api import load_world
from wmr_sense.config import load_yaml
from wmr_sense.sensors.base import MountSpec, Truth
from wmr_sense.sensors.loader import sensor_from_dict
from wmr_sense.vision import jacobians as J

ROOT = Path(__file__).resolve().parent.parent
D, L1, L2 = 2.95, 0.51, 0.11                       # N9
MARKS = np.array([[0.0, -0.5], [-0.5, 0.0], [0.0, 0.5]])


@pytest.fixture(scope="module")
def robot():
    return load_robot(ROOT / "robots" / "pioneer_pan.yaml")


@pytest.fixture(scope="module")
def law(robot):
    return make_controller({"type": "pan_camera_stabilization", "camera": "cam"}, robot, "<test>")


def test_pan_drive_step_is_the_unicycle_arc_plus_the_pan_rate(robot):
    s = robot.initial_state(0.2, -0.1, 0.3)
    assert s.shape == (4,) and s[3] == 0.0
    v, w, wp, dt = 0.4, 0.5, -0.7, 0.2
    out = robot.step(s, [v, w, wp], dt)
    R = v / w
    x = 0.2 + R * (np.sin(0.3 + w * dt) - np.sin(0.3))
    y = -0.1 - R * (np.cos(0.3 + w * dt) - np.cos(0.3))
    assert np.allclose(out, [x, y, 0.3 + w * dt, wp * dt], atol=1e-12)
    assert np.allclose(robot.twist_to_input(0.3, 0.2), [0.3, 0.2, 0.0])
    assert np.allclose(robot.wheel_speeds(robot.input_to_twist([v, w, wp])),
                       [(v + 0.165 * w) / 0.0975, (v - 0.165 * w) / 0.0975])


def pan_camera(variance_px2=2.0):
    data = load_yaml(ROOT / "sensors" / "vision_pan_camera.yaml")
    data["noise"] = {"variance_px2": variance_px2}
    return sensor_from_dict("cam", data, "vision_pan_camera.yaml", "", MountSpec(xyz=(L1, 0.0, 0.4)))


def truth_at(robot, state):
    return Truth(0.0, np.asarray(state, dtype=float), np.zeros(3), np.zeros(2), np.zeros(2), robot)


def test_camera_turns_with_the_pan_joint(robot):
    """Fig. 9.4: the camera centre is Q + L1 (cos phi, sin phi) + L2 (cos(phi+psi), sin(phi+psi)),
    its optical (x) axis along phi + psi."""
    cam = pan_camera()
    x, y, phi, psi = 0.3, -0.4, 0.5, -0.8
    tf = cam.sensor_tf(truth_at(robot, [x, y, phi, psi]))
    c = np.array([x + L1 * np.cos(phi) + L2 * np.cos(phi + psi), y + L1 * np.sin(phi) + L2 * np.sin(phi + psi), 0.4])
    assert np.allclose(tf[:3, 3], c, atol=1e-12)
    assert np.allclose(tf[:3, 0], [np.cos(phi + psi), np.sin(phi + psi), 0.0], atol=1e-12)


def test_a_pan_joint_the_robot_lacks_is_an_error():
    from wmr_sense.errors import WmrSenseError

    cam = pan_camera()
    diff = load_robot(ROOT / "robots" / "pioneer.yaml")
    with pytest.raises(WmrSenseError, match="pan joint 'psi'"):
        cam.sensor_tf(truth_at(diff, [0.0, 0.0, 0.0]))


@pytest.mark.parametrize("state", [(0.0, 0.0, 0.0, 0.0), (-0.8, 0.5, -0.4, 0.35), (0.3, -0.2, 0.25, -0.3)])
def test_rendered_bearings_match_the_model_of_example_9_1(robot, state):
    """The image features of the rendered frame (posts D, E, F of the vision_pan world) equal
    the forward model (9.16), (9.17), (9.23) within a pixel's bearing (1 / fx)."""
    cam = pan_camera(0.0)
    world = load_world("vision_pan")
    m = cam.measure(truth_at(robot, state), world, np.random.default_rng(0))
    f_model, _ = J.pan_camera_features(np.array(state), MARKS, D, L1, L2)
    assert m.valid
    assert np.abs(np.asarray(m.value) - f_model).max() < 1.0 / cam.camera.fx


@pytest.mark.parametrize("state", [(-0.8, 0.5, -0.4, 0.35), (0.05, -0.03, 0.02, -0.01)])
def test_pose_from_image_inverts_the_forward_model(law, state):
    """Gauss-Newton recovers the pose exactly; the book's (9.53) is its first step from x_d = 0,
    accurate near x_d (second order) and off far from it."""
    st = np.array(state)
    f = law.features(st)
    law.reset()
    assert np.abs(law.pose_from_image(f, st[3]) - st[:3]).max() < 1e-9
    J0 = J.pan_camera_jacobian(np.zeros(4), MARKS, D, L1, L2)
    book = np.linalg.solve(J0, np.r_[f - law.features(np.zeros(4)), st[3]])[:3]
    law.spec.__dict__["pose_estimate"] = "linear"
    try:
        assert np.allclose(law.pose_from_image(f, st[3]), book, atol=1e-12)
    finally:
        law.spec.__dict__["pose_estimate"] = "newton"
    err = np.abs(book - st[:3]).max()
    scale = np.abs(st[:3]).max()
    assert err < 3.0 * scale ** 2 if scale < 0.1 else err > 1e-3


def test_pan_rate_makes_z4_decay_as_minus_k4_z4(law):
    """(9.50a): omega_psi = -k4 z4 + theta' with theta' = G(x') u (9.50b): theta' matches a finite
    difference of theta (9.48a) along the unicycle's motion, so z4' = -k4 z4."""
    pose, v, w, h = np.array([-0.7, 0.4, -0.3]), 0.3, 0.4, 1e-6
    nxt = pose + h * np.array([v * np.cos(pose[2]), v * np.sin(pose[2]), w])
    prv = pose - h * np.array([v * np.cos(pose[2]), v * np.sin(pose[2]), w])
    fd = (law.theta(nxt)[0] - law.theta(prv)[0]) / (2 * h)
    assert abs(law.theta_rate(pose, v, w) - fd) < 1e-7
    # at the goal with the camera on S, theta = 0 = psi: z4 = 0
    assert abs(law.theta(np.zeros(3))[0]) < 1e-15
