"""What the filter assumes is separate from what the simulator draws: ``assumed:`` blocks on update
entries replace the sensor's spec (and mount) in the filter's model only; the prediction's wheel
geometry; a beam's R from its own expected range; an optimistic assumption shows as NIS and NEES
above their chi-square bands over Monte-Carlo runs."""
from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import Field

from range_helpers import ROOT, calibration
from sensor_helpers import sensor
from wmr_sense.config import load_yaml
from wmr_sense.errors import ConfigError
from wmr_sense.estimators.base import make_estimator
from wmr_sense.estimators.localization import AssumedOdometry, TickOdometry
from wmr_sense.robots.loader import load_robot
from wmr_sense.sensors.base import Measurement, MeasurementModel, MountSpec, Sensor, SensorSpec, Truth
from wmr_sense.sensors.loader import sensor_from_dict
from wmr_sense.belief import Belief

COMPASS = {"type": "compass", "noise_sigma_deg": 0.5}


def _ekf(updates, sensors, robot=None):
    return make_estimator({"type": "ekf", "updates": updates}, robot, sensors, None, Belief(0.0, np.zeros(3)), "<t>")


def test_assumed_noise_and_mount_change_the_filters_model_only():
    c = sensor(COMPASS, mount=MountSpec(xyz=(0.1, 0, 0.2)))
    est = _ekf([{"sensor": "c", "assumed": {"noise_sigma_deg": 3.0, "mount": {"rpy_deg": [0, 0, 10]}}}], {"c": c})
    twin = est.assumed["c"]
    assert twin is not c and c.spec.noise_sigma_deg == 0.5                     # the simulated sensor is untouched
    m = Measurement("c", 0.0, 0.3, True, "rad")
    model = twin.observe(m, None).model
    assert model.R()[0, 0] == pytest.approx(math.radians(3.0) ** 2 + (c.measurement_model().R()[0, 0]
                                                                          - math.radians(0.5) ** 2))
    assert model.h(np.array([0, 0, 0.3]))[0] == pytest.approx(0.3 + math.radians(10.0))
    assert twin.planar_mount.xy == pytest.approx((0.1, 0.0))                    # the lever arm kept
    plain = _ekf(["c"], {"c": c})
    assert plain.assumed["c"] is c                                              # default: the sensor's own


def test_a_wrong_assumed_field_names_its_place():
    with pytest.raises(ConfigError) as err:
        _ekf([{"sensor": "c", "assumed": {"noise_sigma_dg": 3.0}}], {"c": sensor(COMPASS)})
    assert "updates[0].assumed" in str(err.value) and "noise_sigma_dg" in str(err.value)


def test_assumed_wheel_geometry_scales_the_odometry():
    """Closed form (12.18): dx = r (dθ_R + dθ_L) / 2, dφ = r (dθ_R − dθ_L) / (2 a)."""
    robot = load_robot(ROOT / "robots" / "diff_drive.yaml")
    r, a = robot.wheel_radius, robot.half_track
    m0 = Measurement("enc", 0.0, [0, 0], True, "ticks", {"counts_per_rev": 1000})
    m1 = Measurement("enc", 0.1, [120, 80], True, "ticks", {"counts_per_rev": 1000})
    incs = []
    for assumed in (AssumedOdometry(), AssumedOdometry(wheel_radius_m=1.1 * r, half_track_m=0.8 * a)):
        t = TickOdometry()
        t.increment(m0, robot, assumed)
        incs.append(t.increment(m1, robot, assumed))
    d = 2 * math.pi * np.array([120, 80]) / 1000          # the model's wheel order is (right, left)
    assert incs[0][0] == pytest.approx(r * d.sum() / 2) and incs[0][2] == pytest.approx(r * (d[0] - d[1]) / (2 * a))
    assert incs[1][0] == pytest.approx(1.1 * incs[0][0])
    assert incs[1][2] == pytest.approx(1.1 / 0.8 * incs[0][2])


def test_beam_R_follows_each_beams_expected_range_and_the_ekf_uses_it():
    data = dict(load_yaml(ROOT / "sensors" / "laser_sick_lms200.yaml"), fov_deg=360.0, mixed_pixels=False,
                sigma_fraction=0.01)
    laser = sensor_from_dict("laser", data, "laser", "", MountSpec(xyz=(0.1, 0.0, 2.2)))
    world = calibration()
    model = laser.observe(Measurement("laser", 0.0, np.ones(laser.n_beams), True, "m"), world).model
    x = np.array([0.3, 0.2, 0.4])
    r = model.h(x)
    np.testing.assert_allclose(np.diag(model.R(x)), laser.noise.variance(r))
    assert np.ptp(np.diag(model.R(x))) > 0                        # near and far walls: different R
    assert np.all(np.diag(model.R(x)) <= np.diag(model.R()) + 1e-15)  # the old max-range R bounds it
    from wmr_sense.estimators.ekf import EKFCore
    core = EKFCore(x, np.diag([0.01, 0.01, 0.001]), (False, False, True))
    inn = core.innovation(r, model)
    H = model.H(x)
    # a scan takes the information form: S is not formed, its diagonal is (S = H P H^T + R(x))
    np.testing.assert_allclose(inn.row_variances() - np.einsum("ij,jk,ik->i", H, core.P, H), np.diag(model.R(x)),
                               atol=1e-15)


# ------------------------------------------------------------------ optimism over Monte-Carlo runs
ANCHORS = np.array([[5.0, 2.0], [0.0, 6.0], [-4.0, -3.0]])


class TagSpec(SensorSpec):
    sigma_m: float = Field(0.05, gt=0)


class _Ranges(MeasurementModel):
    def __init__(self, mount, sigma_m):
        self.mount, self.sigma_m, self.dim, self.angular = mount, sigma_m, 3, (False,) * 3

    def h(self, x):
        return np.linalg.norm(ANCHORS - self.mount.origin(x), axis=1)

    def R(self, x=None):
        return self.sigma_m ** 2 * np.eye(3)


class Tag(Sensor):
    type_name, unit, spec_model = "test_tag", "m", TagSpec

    def _measure(self, truth, world, rng):
        return self.measurement_model().h(truth.state) + self.spec.sigma_m * rng.standard_normal(3), True, {}

    def measurement_model(self, world=None):
        return _Ranges(self.planar_mount, self.spec.sigma_m)


def _mean_nis_and_nees(assumed_sigma, runs=10, steps=60):
    robot = load_robot(ROOT / "robots" / "diff_drive.yaml")
    nis, nees = [], []
    for seed in range(runs):
        tag = Tag("tag", TagSpec(type="test_tag", sigma_m=0.05))
        est = make_estimator({"type": "ekf", "updates": [{"sensor": "tag", "assumed": {"sigma_m": assumed_sigma}}],
                              "gate_probability": None, "initial_sigma_xy_m": 0.05},
                             robot, {"tag": tag}, None, Belief(0.0, np.zeros(3)), "<t>")
        rng, x, u = np.random.default_rng(seed), np.zeros(3), np.array([0.3, 0.1])
        x0 = np.array([0.05, 0.05, 0.0]) * rng.standard_normal(3)
        est.core.set(x0, est.core.P)
        for k in range(1, steps + 1):
            x = robot.step(x, u, 0.1)
            est.predict(u, 0.1, 0.1 * k)
            rep = est.update(tag.measure(Truth(0.1 * k, x, robot.input_to_twist(u, x), np.zeros(2), np.zeros(2)),
                                         None, rng))
            nis.append(rep.nis)
            b = est.belief(0.1 * k)
            e = b.state[:3] - x
            e[2] = (e[2] + np.pi) % (2 * np.pi) - np.pi
            nees.append(e @ np.linalg.solve(b.cov, e))
    return float(np.mean(nis)), float(np.mean(nees))


def test_optimistic_assumption_raises_nis_and_nees_above_their_bands():
    """The truth draws 5 cm noise.  Assuming it: mean NIS of 600 3-dof updates inside the 99 %
    band of chi^2(3N)/N; assuming 2 cm (optimistic): NIS ~ 3 (5/2)^2 and NEES far above 3."""
    from scipy import stats
    n = 10 * 60
    lo, hi = stats.chi2.ppf([0.005, 0.995], 3 * n) / n
    nis_ok, nees_ok = _mean_nis_and_nees(0.05)
    nis_opt, nees_opt = _mean_nis_and_nees(0.02)
    assert lo <= nis_ok <= hi
    assert nis_opt > 3 * (0.05 / 0.02) ** 2 * 0.8 and nees_opt > 3 * nees_ok and nees_opt > 9.35
