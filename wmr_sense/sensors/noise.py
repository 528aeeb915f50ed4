"""The noise library: composable error pieces applied as ``value -> piece.apply(value, dt, rng)``.

Each piece draws only from the generator it is handed.  Stateful pieces (per-run bias, scale
factor, Gauss-Markov bias, random walk, latency) keep their state between calls and draw their
per-run constants in :meth:`NoisePiece.reset` (called lazily on the first ``apply`` if the sensor
did not call it).  Amplitudes (``sigma``, ``bias``, ``resolution``, ``min``/``max``) are in the
unit of the value the piece is applied to (the sensor's unit, documented per sensor in
docs/sensors.md); times carry ``_s`` (``tau_s``, ``delay_s``) and densities ``_per_sqrt_s``.
Models follow Gazebo's GaussianNoiseModel (bias with random sign, Gauss-Markov dynamic bias with
exact discretization, quantization) and Webots' lookup tables (noise as a fraction of the
output, linear interpolation, clamped ends); see design/peers.md.

A noise list in YAML, e.g. ``noise: [{type: white, sigma: 0.01}, {type: gauss_markov, sigma: 0.02,
tau_s: 30}, {type: quantization, resolution: 0.001}]``, is validated by :data:`NoiseList` inside a
sensor spec, or by :func:`make_noise` from raw dicts.
"""
from __future__ import annotations

from collections import deque
from typing import Annotated, Any, ClassVar, Literal, Optional, Sequence, Union

import numpy as np
from pydantic import Discriminator, Field, Tag, TypeAdapter, ValidationError, field_validator, model_validator

from ..config import Finite, NonNegFloat, PositiveFloat, Probability, StrictModel, validation_problems
from ..errors import ConfigError


# ----------------------------------------------------------------------------- specs (YAML)

class WhiteSpec(StrictModel):
    """Zero-mean white Gaussian noise of standard deviation ``sigma`` per sample."""
    type: Literal["white"]
    sigma: NonNegFloat


class BiasSpec(StrictModel):
    """Constant bias: ``bias`` fixed, plus ``sigma`` drawn once per run; ``random_sign`` flips it
    with probability 1/2 (Gazebo's turn-on bias)."""
    type: Literal["bias"]
    bias: Finite = 0.0
    sigma: NonNegFloat = 0.0
    random_sign: bool = False


class GaussMarkovSpec(StrictModel):
    """First-order Gauss-Markov bias: stationary std ``sigma``, correlation time ``tau_s``."""
    type: Literal["gauss_markov"]
    sigma: NonNegFloat
    tau_s: PositiveFloat


class RandomWalkSpec(StrictModel):
    """Random walk (integrated white noise) of density ``sigma_per_sqrt_s``, starting at 0."""
    type: Literal["random_walk"]
    sigma_per_sqrt_s: NonNegFloat


class ScaleFactorSpec(StrictModel):
    """Multiplicative error value * (1 + s): ``scale`` fixed (fraction) plus ``sigma`` drawn per run."""
    type: Literal["scale_factor"]
    scale: Finite = 0.0
    sigma: NonNegFloat = 0.0


class QuantizationSpec(StrictModel):
    """Round to the nearest multiple of ``resolution``."""
    type: Literal["quantization"]
    resolution: PositiveFloat


class SaturationSpec(StrictModel):
    """Clip to [``min``, ``max``]."""
    type: Literal["saturation"]
    min: Finite
    max: Finite

    @model_validator(mode="after")
    def _ordered(self):
        if self.max <= self.min:
            raise ValueError("max must be greater than min")
        return self


class DropoutSpec(StrictModel):
    """With ``probability`` per sample the reading is lost (NaN -> invalid measurement)."""
    type: Literal["dropout"]
    probability: Probability


class OutlierSpec(StrictModel):
    """With ``probability`` per sample a gross error of std ``sigma`` is added."""
    type: Literal["outlier"]
    probability: Probability
    sigma: NonNegFloat


class LookupTableSpec(StrictModel):
    """Webots lookup table: rows [input, output, noise fraction]; inputs strictly increasing."""
    type: Literal["lookup_table"]
    table: list[tuple[Finite, Finite, NonNegFloat]] = Field(min_length=2)

    @field_validator("table")
    @classmethod
    def _increasing(cls, rows):
        xs = [r[0] for r in rows]
        if any(b <= a for a, b in zip(xs, xs[1:])):
            raise ValueError("the input column must be strictly increasing")
        return rows


class LatencySpec(StrictModel):
    """Output the value from ``delay_s`` earlier (zero-order hold); NaN until one is that old."""
    type: Literal["latency"]
    delay_s: NonNegFloat


_SPECS = (WhiteSpec, BiasSpec, GaussMarkovSpec, RandomWalkSpec, ScaleFactorSpec, QuantizationSpec, SaturationSpec,
          DropoutSpec, OutlierSpec, LookupTableSpec, LatencySpec)
_TYPE_NAMES = sorted(m.model_fields["type"].annotation.__args__[0] for m in _SPECS)


def _noise_tag(v) -> str:
    """The union member for a piece (dict or model); the ``noise-`` prefix keeps the tag out of
    error field paths (config drops location parts that hold a '-')."""
    return f"noise-{v.get('type') if isinstance(v, dict) else getattr(v, 'type', None)}"


NoiseSpec = Annotated[
    Union[tuple(Annotated[m, Tag(f"noise-{m.model_fields['type'].annotation.__args__[0]}")] for m in _SPECS)],
    Discriminator(_noise_tag, custom_error_type="noise_type",
                  custom_error_message=f"unknown noise type (allowed: {', '.join(_TYPE_NAMES)})")]
NoiseList = list[NoiseSpec]
"""The type of a sensor spec's ``noise:`` field."""


# ----------------------------------------------------------------------------- pieces

class NoisePiece:
    """One error source.  ``shape`` is the shape of the values it will see (per-element state)."""

    stateful: ClassVar[bool] = False

    def __init__(self, spec, shape: tuple = ()):
        self.spec = spec
        self.shape = tuple(shape)
        self._ready = False

    def reset(self, rng: np.random.Generator) -> None:
        """Start of a run: draw per-run constants, clear the state."""
        self._ready = True

    def apply(self, value, dt: float, rng: np.random.Generator):
        """The corrupted value after a step of ``dt`` seconds since the previous call."""
        if not self._ready:
            self.reset(rng)
        return self._apply(np.asarray(value, dtype=float), float(dt), rng)

    def _apply(self, value: np.ndarray, dt: float, rng: np.random.Generator) -> np.ndarray:
        raise NotImplementedError

    def variance(self) -> float:
        """Stationary variance this piece adds (for a measurement model's R); 0 if none/unknown."""
        return 0.0


class White(NoisePiece):
    def _apply(self, value, dt, rng):
        return value + self.spec.sigma * rng.standard_normal(value.shape)

    def variance(self):
        return self.spec.sigma ** 2


class Bias(NoisePiece):
    stateful = True

    def reset(self, rng):
        s = self.spec
        b = s.bias + s.sigma * rng.standard_normal(self.shape)
        if s.random_sign:
            b = np.where(rng.random(self.shape) < 0.5, -b, b)
        self.value = b
        super().reset(rng)

    def _apply(self, value, dt, rng):
        return value + self.value


class GaussMarkov(NoisePiece):
    """b(t+dt) = phi b(t) + sigma sqrt(1 - phi^2) w, phi = exp(-dt/tau): the exact discretization
    of db/dt = -b/tau + sqrt(2 sigma^2/tau) w(t), so statistics do not depend on the step."""

    stateful = True

    def reset(self, rng):
        self.value = self.spec.sigma * rng.standard_normal(self.shape)   # stationary start
        self._step = (None, 0.0, 0.0)                                    # dt, phi, sigma sqrt(1 - phi^2)
        super().reset(rng)

    def _apply(self, value, dt, rng):
        if dt != self._step[0]:               # sensors step at a fixed rate: computed once per dt
            # -expm1(-2dt/tau) = 1 - phi^2 without cancellation for small dt (as Gazebo)
            self._step = (dt, np.exp(-dt / self.spec.tau_s),
                          self.spec.sigma * np.sqrt(-np.expm1(-2.0 * dt / self.spec.tau_s)))
        _, phi, drive = self._step
        self.value = phi * self.value + drive * rng.standard_normal(self.shape)
        return value + self.value

    def variance(self):
        return self.spec.sigma ** 2


class RandomWalk(NoisePiece):
    stateful = True

    def reset(self, rng):
        self.value = np.zeros(self.shape)
        super().reset(rng)

    def _apply(self, value, dt, rng):
        self.value = self.value + self.spec.sigma_per_sqrt_s * np.sqrt(dt) * rng.standard_normal(self.shape)
        return value + self.value


class ScaleFactor(NoisePiece):
    stateful = True

    def reset(self, rng):
        self.value = self.spec.scale + self.spec.sigma * rng.standard_normal(self.shape)
        super().reset(rng)

    def _apply(self, value, dt, rng):
        return value * (1.0 + self.value)


class Quantization(NoisePiece):
    def _apply(self, value, dt, rng):
        r = self.spec.resolution
        return np.rint(value / r) * r          # np.round to 0 decimals, without its wrapper

    def variance(self):
        return self.spec.resolution ** 2 / 12.0


class Saturation(NoisePiece):
    def _apply(self, value, dt, rng):
        return value.clip(self.spec.min, self.spec.max)


class Dropout(NoisePiece):
    def _apply(self, value, dt, rng):
        lost = rng.random(value.shape) < self.spec.probability
        return np.where(lost, np.nan, value)


class Outlier(NoisePiece):
    def _apply(self, value, dt, rng):
        hit = rng.random(value.shape) < self.spec.probability
        size = self.spec.sigma * rng.standard_normal(value.shape)
        return np.where(hit, value + size, value)


class LookupTable(NoisePiece):
    """Webots: output = interp(input), plus Gaussian noise of std |fraction * output|; inputs
    outside the table are clamped to its end rows."""

    def __init__(self, spec, shape=()):
        super().__init__(spec, shape)
        t = np.asarray(spec.table, dtype=float)
        self.x, self.y, self.frac = t[:, 0], t[:, 1], t[:, 2]

    def response(self, value: np.ndarray) -> np.ndarray:
        """The noise-free output."""
        return np.interp(value, self.x, self.y)

    def _apply(self, value, dt, rng):
        out = self.response(value)
        sigma = np.abs(np.interp(value, self.x, self.frac) * out)
        noisy = out + sigma * rng.standard_normal(value.shape)
        return np.where(np.isnan(value), np.nan, noisy)


class Latency(NoisePiece):
    """A delay line: time advances by each call's ``dt``; the output is the newest stored value
    at least ``delay_s`` old (to within 1 ns), NaN before the first such value exists."""

    stateful = True

    def reset(self, rng):
        self.t = 0.0
        self.buffer: deque = deque()
        super().reset(rng)

    def _apply(self, value, dt, rng):
        self.t += dt
        self.buffer.append((self.t, value))
        cutoff = self.t - self.spec.delay_s + 1e-9
        while len(self.buffer) > 1 and self.buffer[1][0] <= cutoff:
            self.buffer.popleft()
        t0, v0 = self.buffer[0]
        return v0 if t0 <= cutoff else np.full(value.shape, np.nan)


PIECES: dict[str, type[NoisePiece]] = {
    "white": White, "bias": Bias, "gauss_markov": GaussMarkov, "random_walk": RandomWalk,
    "scale_factor": ScaleFactor, "quantization": Quantization, "saturation": Saturation,
    "dropout": Dropout, "outlier": Outlier, "lookup_table": LookupTable, "latency": Latency,
}


class NoiseChain:
    """Pieces applied in order (the order of the YAML list)."""

    def __init__(self, pieces: Sequence[NoisePiece] = ()):
        self.pieces = list(pieces)

    def reset(self, rng: np.random.Generator) -> None:
        for p in self.pieces:
            p.reset(rng)

    def apply(self, value, dt: float, rng: np.random.Generator):
        out = np.asarray(value, dtype=float)
        for p in self.pieces:
            out = p.apply(out, dt, rng)
        return out.item() if out.ndim == 0 else out

    def variance(self) -> float:
        """Sum of the stationary variances of the pieces (a default for R)."""
        return float(sum(p.variance() for p in self.pieces))

    def __len__(self) -> int:
        return len(self.pieces)


_LIST_ADAPTER = TypeAdapter(NoiseList)


def make_piece(spec, shape: tuple = ()) -> NoisePiece:
    """The runtime piece for one validated spec."""
    return PIECES[spec.type](spec, shape)


def make_noise(specs: Optional[Sequence[Any]], file: str = "<noise>", field: str = "noise",
               shape: tuple = ()) -> NoiseChain:
    """A NoiseChain from validated spec models or raw dicts (validated here: ConfigError names
    ``file`` and ``field[i]...``)."""
    specs = list(specs or [])
    if any(isinstance(s, dict) for s in specs):
        for i, s in enumerate(specs):
            if isinstance(s, dict) and s.get("type") not in PIECES:
                allowed = ", ".join(sorted(PIECES))
                raise ConfigError(file, f"{field}[{i}].type", f"unknown noise type {s.get('type')!r} (allowed: {allowed})")
        try:
            specs = _LIST_ADAPTER.validate_python(specs)
        except ValidationError as exc:
            problems = validation_problems(exc, file, field, specs)
            raise problems[0] from None
    return NoiseChain([make_piece(s, shape) for s in specs])


__all__ = ["NoiseSpec", "NoiseList", "NoisePiece", "NoiseChain", "make_noise", "make_piece", "PIECES",
           "White", "Bias", "GaussMarkov", "RandomWalk", "ScaleFactor", "Quantization", "Saturation",
           "Dropout", "Outlier", "LookupTable", "Latency"]
