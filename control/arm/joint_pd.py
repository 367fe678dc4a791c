"""Joint-space PD with gravity and Coriolis compensation, holding every arm at a pose."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim import Physics


@dataclass(frozen=True, kw_only=True)
class JointPDConfig:
    """Gains of the joint PD."""

    kp: tuple[float, ...] = (600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0)
    """Stiffness per joint [N m / rad]."""
    kd: tuple[float, ...] = (50.0, 50.0, 50.0, 50.0, 30.0, 25.0, 15.0)
    """Damping per joint [N m s / rad]."""


class JointPD:
    """``tau = Kp (q* - q) - Kd qdot + bias`` for all four arms at once, saturated at the limits.

    `bias` is MuJoCo's ``qfrc_bias`` (gravity, Coriolis), read from the physics each call.
    """

    def __init__(self, physics: Physics, cfg: JointPDConfig | None = None) -> None:
        cfg = cfg or JointPDConfig()
        self._physics = physics
        self._kp = np.asarray(cfg.kp)
        self._kd = np.asarray(cfg.kd)
        self._limit = np.asarray(physics.cfg.torque_limits)
        self.target = np.tile(np.asarray(physics.cfg.ready_q), (4, 1))
        """Joint targets of the four arms, shape (4, 7) [rad]."""
        self._tau = np.zeros((4, 7))

    def compute(self) -> np.ndarray:
        """Torques for the current state, shape (4, 7) [N m]."""
        d = self._physics.data
        q = d.qpos[self._physics.qpos_idx]
        dq = d.qvel[self._physics.dof_idx]
        tau = self._kp * (self.target - q) - self._kd * dq + d.qfrc_bias[self._physics.dof_idx]
        np.clip(tau, -self._limit, self._limit, out=self._tau)
        return self._tau
