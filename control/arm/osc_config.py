"""Gains and safety margins of the operational-space controller (`control.arm.osc`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, kw_only=True)
class OscConfig:
    """Gains and safety margins of the operational-space controller."""

    kp_pos: float = 900.0
    """Position stiffness of the task (per unit task inertia) [1/s^2]."""
    kp_rot: float = 600.0
    """Orientation stiffness of the task [1/s^2]."""
    damping_ratio: float = 1.0
    """Task damping ratio; ``Kd = 2 damping_ratio sqrt(Kp)``."""
    max_pos_error: float = 0.08
    """Position error used by the control law is clipped to this per axis [m]."""
    max_rot_error: float = 0.6
    """Orientation error (``sin(angle) * axis``) is clipped to this per axis [1]."""
    singular_damping_pos: float = 2e-3
    """Added to the linear diagonal of ``J M^-1 J^T`` [1/kg]; bounds Lambda near singularities."""
    singular_damping_rot: float = 2e-2
    """Added to the angular diagonal of ``J M^-1 J^T`` [1/(kg m^2)]."""
    kp_posture: float = 20.0
    """Null-space posture stiffness [N m/rad]."""
    kd_posture: float = 4.0
    """Null-space posture damping [N m s/rad]."""
    limit_margin: float = 0.12
    """Joints closer than this to a position limit are pushed back [rad]."""
    limit_stiffness: float = 300.0
    """Stiffness of the joint-limit push-back [N m/rad]."""
    speed_fraction: float = 0.95
    """Joints faster than this fraction of their speed limit are braked."""
    speed_damping: float = 40.0
    """Damping of the over-speed brake [N m s/rad]."""

    def __post_init__(self) -> None:
        for name in (
            "kp_pos", "kp_rot", "damping_ratio", "max_pos_error", "max_rot_error",
            "singular_damping_pos", "singular_damping_rot", "limit_margin", "speed_fraction",
        ):  # fmt: skip
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"`{name}` must be a finite number > 0, got {value!r}")
        for name in ("kp_posture", "kd_posture", "limit_stiffness", "speed_damping"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"`{name}` must be a finite number >= 0, got {value!r}")

    @property
    def kp(self) -> np.ndarray:
        """Task stiffness per row (linear, angular), shape (6,) [1/s^2]."""
        return np.array([self.kp_pos] * 3 + [self.kp_rot] * 3)

    @property
    def kd(self) -> np.ndarray:
        """Task damping per row, shape (6,) [1/s]."""
        return 2.0 * self.damping_ratio * np.sqrt(self.kp)
