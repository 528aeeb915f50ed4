"""The simulation loop: scenarios, the tick scheduler, logs and run outputs."""
from .belief import Belief

__all__ = ["Belief"]
