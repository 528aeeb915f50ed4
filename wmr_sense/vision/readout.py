"""How a vision system's readings differ from the ideal image features (vision.md §6.2, book
N10/N12): pixel noise of a given variance on every detected image point (N12: 2 px^2),
optional rounding of the detected points to whole pixels (frame quantization of a tracker that
reports integer positions), and missed detections (a frame with no reading).  The frame rate
and the latency are the sensor's ``rate_hz`` and ``latency_s``; a controller running faster
holds the latest delivered frame (zero-order hold between frames)."""
from __future__ import annotations

import numpy as np
from pydantic import Field

from ..config import NonNegFloat, Probability, StrictModel


class PixelNoise(StrictModel):
    variance_px2: NonNegFloat = 0.0          # per image coordinate (N12: 2 px^2)
    round_to_pixel: bool = False
    missed_detection_prob: Probability = 0.0
    max_px: float = Field(1.0e4, gt=0.0)     # sanity bound of a coordinate (px)

    def perturb(self, uv: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Noisy copy of image points (any shape, px).  The draws do not depend on which
        points are missing (NaN), so a lost mark does not shift the others' noise."""
        uv = np.asarray(uv, dtype=float)
        noise = rng.standard_normal(uv.shape) * np.sqrt(self.variance_px2)
        out = uv + noise
        return np.round(out) if self.round_to_pixel else out

    def missed(self, rng: np.random.Generator) -> bool:
        """One draw per frame, taken whatever the probability (seeded streams stay aligned)."""
        return bool(rng.random() < self.missed_detection_prob)
