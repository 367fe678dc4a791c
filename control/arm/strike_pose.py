"""Strike poses: inverse kinematics of the paddle face at contact, from several seeds and faces.

Each candidate solves the face centre and normal (`control.arm.ik`, roll free) from a seed; with
`ArmPlanConfig.two_sided` the back face (the same geom, one thickness behind) can be placed too
(the planner tries it when the front face cannot make the strike). The candidates are ranked by
the time their joint travel takes at the speed limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from control.arm.ik import compute_pose_ik, compute_seeds
from control.arm.plan_config import ArmPlanConfig
from control.kinematics import ArenaKinematics


@dataclass(frozen=True, kw_only=True, eq=False)
class StrikePose:
    """One inverse-kinematics solution for a strike."""

    travel: float
    """Time to reach it from the reference joints at the speed limits [s]."""
    q: np.ndarray
    """Joint positions, shape (7,) [rad]."""
    side: float
    """+1 when the front face strikes, -1 the back face."""
    residual: float
    """``sqrt(|dp|^2 + (angle_weight angle)^2)`` of the solution [m]."""
    converged: bool
    """Within the residual tolerances."""


def compute_strike_poses(
    kin: ArenaKinematics,
    robot: int,
    face_pos,
    normal,
    q_ref,
    *,
    cfg: ArmPlanConfig,
    sides: tuple[float, ...] | None = None,
) -> list[StrikePose]:
    """Strike poses from every seed and face; converged first, then by travel time.

    Args:
        kin: The arena's kinematics.
        robot: Which arm.
        face_pos: Face centre at contact, shape (3,) [m].
        normal: Unit face normal at contact, shape (3,).
        q_ref: Reference joints (seeds and travel times are taken from them), shape (7,) [rad].
        cfg: The planner's configuration (`ik`, `two_sided`, `paddle_thickness`, residuals).
        sides: The faces to place: +1 the front, -1 the back (default: both with
            `ArmPlanConfig.two_sided`, else the front).
    """
    faces = ((1.0, -1.0) if cfg.two_sided else (1.0,)) if sides is None else sides
    rows = []  # (side, face centre, seed): each face from the first two seeds, solved at once
    for side in faces:
        pos = face_pos if side > 0 else face_pos - cfg.paddle_thickness * normal
        rows += [(side, pos, seed) for seed in compute_seeds(kin, robot, pos, q_ref)[:2]]
    row_sides = np.array([side for side, _, _ in rows])
    qs, pos_errs, angles = compute_pose_ik(
        kin, robot, np.array([pos for _, pos, _ in rows]), row_sides[:, None] * normal,
        np.array([seed for _, _, seed in rows]), q_ref=q_ref, cfg=cfg.ik,
    )  # fmt: skip
    out: list[StrikePose] = []
    for side, q, pos_err, angle in zip(row_sides, qs, pos_errs.tolist(), angles.tolist()):
        ok = pos_err <= cfg.max_pos_residual and angle <= cfg.max_angle_residual
        if all(np.abs(q - other.q).max() > 1e-3 for other in out):
            travel = float(np.max(np.abs(q - q_ref) / kin.speed_limits))
            residual = math.hypot(pos_err, cfg.ik.angle_weight * angle)
            out.append(
                StrikePose(travel=travel, q=q, side=float(side), residual=residual, converged=ok)
            )
    out.sort(key=lambda c: (not c.converged, c.travel if c.converged else c.residual))
    return out
