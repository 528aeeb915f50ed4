"""wmr-sense: simulated sensors, pose estimators and the book's controllers for wheeled mobile robots."""
from __future__ import annotations

__version__ = "0.1.0"
