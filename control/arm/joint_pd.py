"""Joint-space PD with gravity and Coriolis compensation, holding every arm at a pose."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from control.arm.osc import NonFiniteControl, compute_nonfinite_message
from sim import Physics
from sim.physics import is_all_finite


@dataclass(frozen=True, kw_only=True)
class JointPDConfig:
    """Gains of the joint PD."""

    kp: tuple[float, ...] = (600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0)
    """Stiffness per joint [N m / rad]."""
    kd: tuple[float, ...] = (50.0, 50.0, 50.0, 50.0, 30.0, 25.0, 15.0)
    """Damping per joint [N m s / rad]."""


class JointPD:
    """``tau = Kp (q* - q) - Kd qdot + bias`` for all four arms at once, saturated at the limits.

    `bias` is MuJoCo's ``qfrc_bias`` (gravity, Coriolis), read from the physics each call. A NaN
    or an infinity is never saturated into a limit torque: `compute` raises `NonFiniteControl`.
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
        """Torques for the current state, shape (4, 7) [N m] (reused by the next call).

        Raises:
            NonFiniteControl: a NaN or an infinity in the state, `target` or the torques; the
                reused output array then holds NaN.
        """
        d = self._physics.data
        q = d.qpos[self._physics.qpos_idx]
        dq = d.qvel[self._physics.dof_idx]
        bias = d.qfrc_bias[self._physics.dof_idx]
        tau = self._kp * (self.target - q) - self._kd * dq + bias
        # Checked before the clip, which would turn an infinity into a limit torque.
        if not is_all_finite(tau.reshape(-1)):
            quantities = {"q": q, "dq": dq, "target": self.target, "bias": bias, "torque": tau}
            self._tau.fill(np.nan)  # A stale reference to the reused buffer is no torque either.
            raise NonFiniteControl(compute_nonfinite_message("joint PD", quantities))
        np.clip(tau, -self._limit, self._limit, out=self._tau)
        return self._tau
