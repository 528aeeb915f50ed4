"""Test-only components for the study tests, imported by study files through ``plugins:``
(in the study process and in every worker)."""
from __future__ import annotations

from typing import Literal, Optional

from wmr_sense.config import NonNegFloat
from wmr_sense.control.base import register_controller
from wmr_sense.control.lyapunov import LyapunovSpec, LyapunovTracking


class FaultySpec(LyapunovSpec):
    type: Literal["test_faulty_tracking"]
    fail_at_s: Optional[NonNegFloat] = None    # raise once the run reaches this time


@register_controller
class FaultyTracking(LyapunovTracking):
    """The C1 tracker that raises a RuntimeError at ``fail_at_s`` (a trial that crashes)."""

    type_name = "test_faulty_tracking"
    spec_model = FaultySpec

    def command(self, belief, reference, t):
        if self.spec.fail_at_s is not None and t >= self.spec.fail_at_s:
            raise RuntimeError(f"test fault at t = {t:.2f} s")
        return super().command(belief, reference, t)
