"""Differential drive carrying a pan (rotating) camera: the robot of book Fig. 9.4 (Example 9.1,
Sec 9.5.1).

The state is the pose of (9.43), ``(x, y, phi, psi)``, with ``psi`` the pan angle of the camera
relative to the body (CCW, radians, not wrapped: a joint angle); the input is
``(v, omega, omega_psi)`` (9.51), the unicycle's (v, omega) of (9.44) and the pan rate
``psi' = omega_psi``.  The wheels are those of :class:`~.diff_drive.DiffDrive` (the pan input
turns no wheel); a step is the exact unicycle arc plus ``psi + omega_psi dt``.

A camera that turns with the pan joint is a feature camera with ``pan`` set (see
:mod:`wmr_sense.vision.sensor`): its frame is the body frame moved to the pan axis (the mount's
``xyz``, L1 ahead of Q in Fig. 9.4), turned by psi about the vertical, then moved ``arm_m`` (L2)
along the turned axis.
"""
from __future__ import annotations

import numpy as np

from .base import register_robot, se2_exp_step
from .diff_drive import DiffDrive


@register_robot
class DiffDrivePan(DiffDrive):
    """:class:`DiffDrive` with a pan joint psi (input omega_psi), the robot of Fig. 9.4."""

    name = "diff_drive_pan"
    state_names = ("x", "y", "phi", "psi")
    input_names = ("v", "omega", "omega_psi")
    drive_inputs = (0, 1)
    # (v, omega, omega_psi) -> body twist (v, 0, omega); twist_to_input gives omega_psi = 0
    input_matrix = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]])

    def _internal_rates(self, state, u) -> np.ndarray:
        return np.array([float(u[2])])

    def _integrate(self, state: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
        out = se2_exp_step(state, self.input_to_twist(u, state), dt)
        out[3] = state[3] + float(u[2]) * dt
        return out
