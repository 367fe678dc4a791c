"""Moves to rest: the follow-through after a strike and rest-to-rest moves within a budget.

After contact the arm decelerates to rest along its contact velocity (a smoothstep over the
follow-through time ``t_f``, stopping at ``q_f = q_hit + dq_hit t_f / 2``), then moves back to
the ready pose with ramp-cruise-ramp profiles (`control.arm.joint_plan`) at a fraction of the
speed and acceleration limits (`ArmPlanConfig.move_speed_fraction`, `move_acc_fraction`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from control.arm.joint_plan import compute_ramp_profile
from control.arm.plan_config import ArmPlanConfig
from control.kinematics import NQ


@dataclass(frozen=True, kw_only=True)
class MoveBudget:
    """Speeds and accelerations a move may use."""

    speed: np.ndarray
    """Speed budget of each joint, shape (7,) [rad/s]."""
    acc: np.ndarray
    """Acceleration budget of each joint, shape (7,) [rad/s^2]."""
    min_time: float
    """Shortest move [s]."""


def build_move_budget(speed_limits, acc_limits, cfg: ArmPlanConfig) -> MoveBudget:
    """The move budget of `cfg` from the joints' speed [rad/s] and acceleration [rad/s^2] limits."""
    return MoveBudget(
        speed=np.asarray(speed_limits, dtype=float) * cfg.move_speed_fraction,
        acc=np.asarray(acc_limits, dtype=float) * cfg.move_acc_fraction,
        min_time=cfg.min_move_time,
    )


def compute_move_time(q0, dq0, q_goal, budget: MoveBudget) -> float:
    """Shortest duration (to ~10 %) of a move from (`q0`, `dq0`) to rest at `q_goal` within
    `budget` [s]."""
    speed, acc = budget.speed, budget.acc
    d = np.abs(q_goal - q0) + 0.5 * dq0**2 / acc
    # Symmetric ramps at the best cruise speed: T = D / vc + 1.5 vc / a.
    vc = np.minimum(speed, np.sqrt(d * acc / 1.5))
    t = float(np.max(np.where(d > 1e-9, d / np.maximum(vc, 1e-9) + 1.5 * vc / acc, 0.0)))
    t = max(t, budget.min_time)
    for _ in range(20):
        if compute_ramp_profile(q0, dq0, q_goal, np.zeros(NQ), t, speed, acc).ratio <= 1.0:
            break
        t *= 1.1
    return t


def compute_follow_through(
    q_hit, dq_hit, *, acc_limits: np.ndarray, lower: np.ndarray, upper: np.ndarray,
    cfg: ArmPlanConfig,
) -> tuple[float, np.ndarray] | str:  # fmt: skip
    """Deceleration time [s] and stop joints ``q_f = q_hit + dq_hit t_f / 2`` [rad] after a
    contact at (`q_hit`, `dq_hit`), shortened to stop inside [`lower`, `upper`] [rad]; or why
    there is none (a joint would need more than `acc_limits` [rad/s^2] to stop in time)."""
    acc = acc_limits * cfg.follow_acc_fraction
    t_f = float(np.clip(np.max(1.5 * np.abs(dq_hit) / acc), cfg.follow_min, cfg.follow_max))
    q_f = q_hit + 0.5 * t_f * dq_hit
    over = np.maximum(q_f - upper, 0.0) + np.maximum(lower - q_f, 0.0)
    if over.max() > 0:
        room = np.where(dq_hit > 0, upper - q_hit, q_hit - lower)
        speed = np.maximum(np.abs(dq_hit), 1e-9)
        t_f = float(np.min(np.where(over > 0, 2.0 * np.maximum(room, 0.0) / speed, np.inf)))
        need = 1.5 * np.abs(dq_hit) / max(t_f, 1e-9)
        j = int(np.argmax(need / acc_limits))
        if need[j] > acc_limits[j] or t_f < 1e-3:
            return f"follow-through runs joint {j + 1} into its limit"
        q_f = np.clip(q_hit + 0.5 * t_f * dq_hit, lower, upper)
    return t_f, q_f
