"""The truth pass-through: the belief *is* the true state (for truth-fed comparison runs)."""
from __future__ import annotations

from typing import Literal

from ..belief import Belief
from .base import Estimator, EstimatorSpec, register_estimator


class TruthSpec(EstimatorSpec):
    type: Literal["truth"]


@register_estimator
class TruthPassThrough(Estimator):
    """Reports the true state with zero covariance.  The only estimator that reads the truth;
    the simulator wires ``truth_source`` explicitly so the peeking is visible."""

    type_name = "truth"
    spec_model = TruthSpec
    uses_truth = True

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.truth_source = None

    def predict(self, u, dt, t):
        return None

    def update(self, measurement):
        return None

    def reads(self, sensor: str) -> bool:
        """No reading changes the truth."""
        return False

    def belief(self, t):
        truth = self.truth_source()
        return Belief(t, truth.state.copy(), None, truth.twist.copy())
