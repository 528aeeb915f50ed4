"""The measurement-model contract: every shipped model satisfies the protocol and its H is the
finite difference of its h; readings carry their own R (GPS); the mount helpers are the mount
transform; localization and SLAM share one range-bearing model; the documented user-defined
sensor example runs and localizes."""
import math
import re
from pathlib import Path

import numpy as np
import pytest

from sensor_helpers import sensor, truth
from wmr_sense.sensors.base import Measurement, MeasurementModel, MountSpec, PlanarMount, RangeBearingModel, StackedModel
from wmr_sense.sensors.beacons import BeaconBearingModel, BeaconRangeModel
from wmr_sense.sensors.compass import HeadingModel
from wmr_sense.sensors.gps import GpsPositionModel

ROOT = Path(__file__).resolve().parent.parent
X = np.array([1.3, -0.7, 2.4])


def fd(model, x, eps=1e-6):
    cols = []
    for i in range(x.size):
        d = np.zeros_like(x)
        d[i] = eps
        cols.append(model.residual(model.h(x + d), model.h(x - d)) / (2 * eps))
    return np.stack(cols, axis=1)


MOUNT = PlanarMount((0.2, -0.15), 0.4)
BEACONS = np.array([[0.0, 0.0, 2.5], [10.0, 0.0, 2.0], [3.0, 8.0, 2.5]])
MODELS = {
    "heading": HeadingModel(0.4, 1e-4),
    "beacon ranges": BeaconRangeModel(BEACONS, MOUNT.xy, 0.3, MOUNT.yaw, 1e-4),
    "beacon bearings": BeaconBearingModel(BEACONS, MOUNT.xy, 0.3, MOUNT.yaw, 1e-4),
    "gps": GpsPositionModel(MOUNT, np.diag([4.0, 9.0])),
    "range-bearing": RangeBearingModel((4.0, 2.0), MOUNT.xy, MOUNT.yaw, 0.05, 0.01),
    "stacked": StackedModel([RangeBearingModel((4.0, 2.0), MOUNT.xy, MOUNT.yaw, 0.05, 0.01), HeadingModel(0.0, 1e-4)]),
}


@pytest.mark.parametrize("name", MODELS)
def test_models_satisfy_the_protocol_and_their_jacobian_is_the_finite_difference(name):
    model = MODELS[name]
    assert isinstance(model, MeasurementModel)
    z = model.h(X)
    assert z.shape == (model.dim,) and len(model.angular) == model.dim
    np.testing.assert_allclose(model.H(X), fd(model, X), atol=1e-7)
    R = model.R(X)
    assert R.shape == (model.dim, model.dim) and np.all(np.linalg.eigvalsh(R) > 0)
    np.testing.assert_array_equal(model.R(X), model.R())          # none of these depends on the state


def test_residual_wraps_angular_rows_only():
    m = MODELS["range-bearing"]
    np.testing.assert_allclose(m.residual([1.0, math.pi - 0.01], [3.0, -math.pi + 0.01]), [-2.0, -0.02], atol=1e-12)
    assert list(m.valid(np.array([1.0, np.nan]))) == [True, False]


def test_planar_mount_is_the_mount_transform():
    spec = MountSpec(xyz=(0.3, -0.1, 0.5), rpy_deg=(0.0, 0.0, 25.0))
    pm = spec.planar()
    assert pm.yaw == pytest.approx(math.radians(25.0)) and pm.xy == pytest.approx((0.3, -0.1))
    body = np.eye(4)
    c, s = math.cos(X[2]), math.sin(X[2])
    body[:2, :2], body[:2, 3] = [[c, -s], [s, c]], X[:2]
    np.testing.assert_allclose(pm.origin(X), (body @ spec.transform())[:2, 3], atol=1e-12)
    eps = 1e-6
    np.testing.assert_allclose(pm.dlever_dphi(X[2]), (pm.lever(X[2] + eps) - pm.lever(X[2] - eps)) / (2 * eps), atol=1e-8)


def test_slam_and_localization_share_the_range_bearing_model():
    """A landmark held in the state at its map position predicts what the map model predicts,
    and its landmark columns are minus the position columns (12.67)."""
    loc = RangeBearingModel((4.0, 2.0), MOUNT.xy, MOUNT.yaw, 0.05, 0.01)
    slam = loc.in_state(3)
    xa = np.concatenate([X, [4.0, 2.0]])
    np.testing.assert_allclose(slam.h(xa), loc.h(X), atol=1e-15)
    np.testing.assert_allclose(slam.H(xa)[:, :3], loc.H(X))
    np.testing.assert_allclose(slam.H(xa)[:, 3:], -loc.H(X)[:, :2], atol=1e-12)
    np.testing.assert_allclose(slam.H(xa), fd(slam, xa), atol=1e-7)
    np.testing.assert_array_equal(slam.R(), loc.R())


def test_gps_reading_carries_its_own_covariance():
    """The R of a fix is the covariance reported with it, even after a later fix with another
    satellite geometry (a delayed reading keeps its own R)."""
    from wmr_sense.world import World
    campus = World.load("campus")
    s = sensor({"type": "gps", "uere_sigma_m": 3.0}, mount=MountSpec(xyz=(0.2, 0.0, 0.5)))
    g = np.random.default_rng(3)
    s.reset(g)
    first = s.measure(truth(pose=(0.0, 0.0, 0.0), t=0.0), campus, g)
    later = s.measure(truth(pose=(0.0, 0.0, 0.0), t=3000.0), campus, g)
    assert first.valid and later.valid and not np.allclose(first.cov, later.cov)
    np.testing.assert_array_equal(first.cov, np.array(first.extra["cov_m2"]))
    for m in (first, later):
        obs = s.observe(m, campus)
        np.testing.assert_array_equal(obs.model.R(X), m.cov)


def test_documented_user_defined_sensor_feeds_the_ekf(monkeypatch, capsys):
    """The example of docs/estimators.md, run as written: the EKF, started 0.36 m and 5 deg off,
    ends within a few of the tag's 5 cm range sigmas of the truth."""
    text = (ROOT / "docs" / "estimators.md").read_text()
    code = re.search(r"<!-- example: user-defined-sensor -->\n```python\n(.*?)```", text, re.S).group(1)
    assert len(code.splitlines()) <= 40
    monkeypatch.chdir(ROOT)
    scope: dict = {}
    exec(compile(code, "docs/estimators.md", "exec"), scope)
    est, x = scope["est"], scope["x"]
    err = np.hypot(*(est.belief(20.0).state[:2] - x[:2]))
    assert err < 0.1
    assert est.gate.counts()["uwb"]["accepted"] >= 190
    assert "error (m):" in capsys.readouterr().out


def test_compass_model_predicts_its_hard_iron_deflection():
    """On a world, the compass model is the sensor's own noise-free chain: it equals a noise-free
    reading at every heading (hard iron 0.36 uT deflects it up to ~1 deg), so its R is the noise."""
    from wmr_sense.world import World
    office = World.load("office")
    c = sensor({"type": "compass", "hard_iron_uT": [0.3, -0.2]}, mount=MountSpec(xyz=(0.1, 0, 0.25)))
    model = c.observe(Measurement("c", 0.0, 0.0, True, "rad"), office).model
    bare = c.measurement_model()                                  # without the world: the bare heading
    worst = 0.0
    for phi in np.linspace(-3.1, 3.1, 25):
        z = c.measure(truth(pose=(3.0, 3.0, phi)), office, np.random.default_rng(0)).value
        assert model.h(np.array([3.0, 3.0, phi]))[0] == pytest.approx(z, abs=1e-12)
        worst = max(worst, abs(float(bare.residual(np.array([z]), bare.h(np.array([3.0, 3.0, phi])))[0])))
        np.testing.assert_allclose(model.H(np.array([3.0, 3.0, phi])), fd(model, np.array([3.0, 3.0, phi])), atol=1e-6)
    assert math.radians(0.5) < worst < math.radians(1.5)
