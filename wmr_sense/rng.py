"""Seeded randomness: one independent ``numpy.random.Generator`` per named component.

A run seed and a component name (e.g. ``"sensor/sonar_ring"``) give a stream that does not
depend on which other components exist or in what order they draw, so adding a sensor never
changes another sensor's noise, and a run is bit-identical wherever it runs.
"""
from __future__ import annotations

import hashlib

import numpy as np


def _name_words(name: str) -> list[int]:
    digest = hashlib.sha256(name.encode("utf-8")).digest()
    return [int.from_bytes(digest[i:i + 4], "little") for i in range(0, 16, 4)]


def component_seed(seed: int, name: str) -> np.random.SeedSequence:
    """The SeedSequence of component ``name`` in a run seeded with ``seed``."""
    if seed < 0:
        raise ValueError("seed must be a non-negative integer")
    return np.random.SeedSequence([int(seed), *_name_words(name)])


def component_rng(seed: int, name: str) -> np.random.Generator:
    """The Generator of component ``name`` in a run seeded with ``seed``."""
    return np.random.Generator(np.random.PCG64(component_seed(seed, name)))


class RngFactory:
    """Hands out per-component generators for one run; asking twice gives the same stream object."""

    def __init__(self, seed: int):
        self.seed = int(seed)
        self._streams: dict[str, np.random.Generator] = {}

    def get(self, name: str) -> np.random.Generator:
        if name not in self._streams:
            self._streams[name] = component_rng(self.seed, name)
        return self._streams[name]
