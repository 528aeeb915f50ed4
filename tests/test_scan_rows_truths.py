"""Range scans and the rows of a reading against independent truths: the thinned rows are indexes
(an empty selection too), a scan gated as a whole is reported and counted under its sensor and a
scan that breaks the filter is a divergence at the reading's time, a particle filter whose every
particle has zero likelihood for a scan says so and keeps its cloud, and a ray sensor's reading is
the same whether it is measured at once or through a batched cast (the one random stream handed
to the request and to the hits)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from test_localization_truths import _sweeping_laser_filter
from wmr_sense.estimators.localization import subsample_rows
from wmr_sense.sensors.base import Measurement, RayRequest, RaySensor, SensorSpec, Truth


def _scan(est, laser, world, t=2.0):
    """A noise-free scan of the filter's own estimate (every beam valid)."""
    model = laser.measurement_model(world)
    z = model.h(est.core.x)
    return Measurement("laser", t, z, True, "m", {"beam_valid": np.ones(z.size, bool)})


# ---------------------------------------------------------------- the rows kept

@pytest.mark.parametrize("max_rows", [None, 1, 4])
def test_the_rows_kept_are_an_index_even_when_none_are_left(max_rows):
    """No usable beam in, no beam out: still an integer index (it selects nothing), and rows given
    as a list index the reading as they are."""
    z = np.arange(10.0)
    none = subsample_rows([], max_rows)
    assert none.dtype.kind == "i" and z[none].size == 0
    some = subsample_rows([1, 4, 6], max_rows)
    want = [1, 4, 6] if max_rows is None or max_rows >= 3 else [1]
    assert some.dtype.kind == "i" and z[some].tolist() == [float(r) for r in want]


# ---------------------------------------------------------------- a whole scan and the time of a failure

def test_a_scan_gated_as_a_whole_is_reported_and_counted_under_its_sensor():
    est, laser, world, _, _ = _sweeping_laser_filter(gate="reading")
    rep = est.update(_scan(est, laser, world))
    assert rep.sensor == "laser" and rep.accepted and rep.dim == 36
    assert est.gate.counts() == {"laser": {"accepted": 1, "rejected": 0}}


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@pytest.mark.parametrize("gate", ["reading", "rows"])
def test_a_scan_that_breaks_the_filter_is_a_divergence_at_the_readings_time(gate):
    """A filter whose covariance has gone infinite cannot weigh a scan: nothing is applied and the
    divergence event carries the reading's time and the sensor's name."""
    est, laser, world, _, _ = _sweeping_laser_filter(gate=gate)
    m = _scan(est, laser, world, t=2.0)
    est.core.P[0, 0] = np.inf
    x = est.core.x.copy()
    rep = est.update(m)
    assert rep.sensor == "laser" and rep.accepted is False
    np.testing.assert_array_equal(est.core.x, x)
    assert est.diverged and est.events[-1]["time_s"] == 2.0 and est.events[-1]["message"].startswith("laser ")


# ---------------------------------------------------------------- a scan no particle explains

@pytest.mark.filterwarnings("ignore::RuntimeWarning")       # log(0): the zero likelihoods
def test_a_scan_no_particle_explains_is_refused_with_its_reason():
    """With z_hit = 1 (no random term) and a narrow hit, a scan of 0.3 m on every beam from a robot
    far from every wall has likelihood exactly 0 for every particle: the update is refused, the
    event names the reason, and the cloud and its weights stay as they were."""
    from wmr_sense.belief import Belief
    from wmr_sense.estimators.base import make_estimator

    est, laser, world, _, _ = _sweeping_laser_filter()
    lo, hi = world.bounds[0, :2], world.bounds[1, :2]
    middle = 0.5 * (lo + hi)
    assert world.obstacle_distance(np.array([[*middle, 2.2]]))[0] > 1.0
    pf = make_estimator({"type": "pf", "particles": 50, "updates": ["laser"], "initial_sigma_xy_m": 0.05,
                         "range_likelihood": {"z_hit": 1.0, "sigma_hit_m": 0.01}},
                        None, {"laser": laser}, world, Belief(0.0, np.array([*middle, 0.4])), "<t>")
    pf.reset(np.random.default_rng(1))
    parts, w = pf.core.particles.copy(), pf.core.weights.copy()
    rep = pf.update(Measurement("laser", 1.5, np.full(36, 0.3), True, "m", {"beam_valid": np.ones(36, bool)}))
    assert rep.sensor == "laser" and rep.accepted is False
    assert pf.events[-1] == {"time_s": 1.5, "kind": "divergence", "estimator": "pf",
                             "message": "laser particle weights failed: every particle has zero likelihood"}
    np.testing.assert_array_equal(pf.core.particles, parts)
    np.testing.assert_array_equal(pf.core.weights, w)


# ---------------------------------------------------------------- a ray sensor's random stream

class _JitteredRanger(RaySensor):
    """One ray along the body x axis turned by a random jitter drawn at the request, and a range
    noise drawn from the hits: both from the stream the reading is given."""

    type_name = "jittered_test_ranger"
    unit = "m"

    def ray_request(self, truth, rng):
        a = truth.state[2] + rng.normal(0.0, 0.1)
        return RayRequest(np.array([[truth.state[0], truth.state[1], 0.5]]), np.array([[math.cos(a), math.sin(a), 0.0]]),
                          50.0, {"angle": a})

    def from_hits(self, request, hits, truth, world, rng):
        return float(hits[0] + rng.normal(0.0, 0.01)), True, {"angle": request.data["angle"]}


class _WallAtX:
    """A world of one wall, the plane x = x_wall: the cast is the distance along each ray."""

    def __init__(self, x_wall):
        self.x_wall = x_wall

    def cast(self, origins, directions, max_range):
        return np.minimum((self.x_wall - origins[:, 0]) / directions[:, 0], max_range)


def test_a_ray_sensor_draws_its_request_and_its_hits_from_the_readings_stream():
    """The range to the wall x = 5 from x = 1 along a ray turned by the jitter a is 4 / cos(a), plus
    the range noise: a and the noise are the first two normal draws of the reading's stream, the
    same when the reading is measured at once and when its request is cast in a batch."""
    sensor = _JitteredRanger("r", SensorSpec(type="jittered_test_ranger"))
    truth = Truth(0.7, np.array([1.0, 2.0, 0.2]), np.zeros(3), np.zeros(2), np.zeros(2), None, None)
    world = _WallAtX(5.0)
    once = sensor.measure(truth, world, np.random.default_rng(7))
    g = np.random.default_rng(7)
    req = sensor.ray_request(truth, g)
    batched = sensor.finish(req, world.cast(req.origins, req.directions, req.max_range), truth, world, g)
    draws = np.random.default_rng(7).normal(size=2)
    a = 0.2 + 0.1 * draws[0]
    assert once.extra["angle"] == pytest.approx(a, abs=1e-15)
    assert once.value == pytest.approx(4.0 / math.cos(a) + 0.01 * draws[1], abs=1e-12)
    assert (once.value, once.extra, once.time_s) == (batched.value, batched.extra, batched.time_s)


# ---------------------------------------------------------------- a moved beam's odometry variance, exactly

class _Gradients:
    """A scan model reduced to its range gradients d r_k / d x at the estimate (one row a beam)."""

    def __init__(self, H):
        self._H = np.asarray(H, dtype=float)

    def H(self, x):
        return self._H


def _wheel_law(delta, noise, a):
    """The increment's covariance written out: slip, lateral, turn and drift terms, plus each wheel's
    distance ds_R,L = dx +- a dphi erring by N(0, s^2 |ds|) through dx = (ds_R + ds_L) / 2,
    dphi = (ds_R - ds_L) / (2a)."""
    dx, dy, dphi = delta
    d = math.hypot(dx, dy)
    Q = np.diag([noise["slip_sigma_m_per_sqrt_m"] ** 2 * d, noise["lateral_sigma_m_per_sqrt_m"] ** 2 * d,
                 noise["turn_sigma_rad_per_sqrt_rad"] ** 2 * abs(dphi) + noise["drift_sigma_rad_per_sqrt_m"] ** 2 * d])
    s2 = noise["wheel_slip_sigma_m_per_sqrt_m"] ** 2
    J = np.array([[0.5, 0.5], [0.0, 0.0], [0.5 / a, -0.5 / a]])
    return Q + J @ np.diag([s2 * abs(dx + a * dphi), s2 * abs(dx - a * dphi)]) @ J.T


@pytest.mark.parametrize("wheel_slip", [0.0, 0.05])
def test_a_moved_beams_variance_is_its_increments_covariance_through_its_range_gradient(wheel_slip):
    """The beam taken at x (+) delta_k: with p = x (+) delta_k, d r / d x = d r / d p . dp/dx, so the
    gradient in the increment is g = H_k (dp/dx)^-1 dp/d delta, and the beam's extra variance is
    g^T Q(delta_k) g with Q the law written out above (every term on, the wheel slip with its cross
    term); exact to rounding for gradients and increments of every sign."""
    noise = {"slip_sigma_m_per_sqrt_m": 0.03, "lateral_sigma_m_per_sqrt_m": 0.011, "turn_sigma_rad_per_sqrt_rad": 0.05,
             "drift_sigma_rad_per_sqrt_m": 0.021, "wheel_slip_sigma_m_per_sqrt_m": wheel_slip}
    est, *_ = _sweeping_laser_filter(noise_over=noise)
    a = est._half_track
    x = est.core.x
    g = np.random.default_rng(3)
    H = g.normal(size=(7, 3))
    deltas = np.column_stack([g.uniform(-0.3, 0.3, 7), g.uniform(-0.05, 0.05, 7), g.uniform(-0.6, 0.6, 7)])
    deltas[0] = [0.2, 0.0, 0.0]                          # straight: both wheels alike, no cross term
    deltas[1] = [0.0, 0.0, 0.5]                          # on the spot: the wheels turn opposite ways
    got = est._beam_pose_variance(_Gradients(H), deltas)
    c, s = math.cos(x[2]), math.sin(x[2])
    for k, dk in enumerate(deltas):
        dp_dx = np.array([[1.0, 0.0, -s * dk[0] - c * dk[1]], [0.0, 1.0, c * dk[0] - s * dk[1]], [0.0, 0.0, 1.0]])
        dp_dd = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        gk = H[k] @ np.linalg.solve(dp_dx, dp_dd)
        assert got[k] == pytest.approx(gk @ _wheel_law(dk, noise, a) @ gk, rel=1e-11, abs=1e-16)
