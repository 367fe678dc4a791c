"""Is a strike trajectory doable by the Panda? Checked before the arm moves.

The paddle reference is sampled every `FeasibilityConfig.dt`; damped least-squares inverse
kinematics (with the same null-space posture as the controller) tracks it from the start joints,
finite differences give joint speeds and accelerations, and inverse dynamics (Pinocchio RNEA)
gives the torques. The strike is feasible when every sample is reached, inside the joint limits,
below a fraction of the speed limits and below a fraction of the torque limits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from control.kinematics import NQ, ArenaKinematics
from control.rotations import compute_log
from control.trajectory import (
    PaddleState,
    StrikeGoal,
    StrikeTrajectory,
    TrajectoryConfig,
    build_strike_trajectory,
)
from sim.constants import check_robot


@dataclass(frozen=True, kw_only=True)
class FeasibilityConfig:
    """Margins and resolution of the feasibility check."""

    dt: float = 0.01
    """Sampling period of the reference [s]."""
    speed_margin: float = 0.9
    """Allowed fraction of each joint's speed limit."""
    torque_margin: float = 0.8
    """Allowed fraction of each joint's torque limit (the rest is left for feedback)."""
    limit_margin: float = 0.05
    """Joints must stay this far inside their position limits [rad]."""
    pos_tolerance: float = 0.005
    """Largest inverse-kinematics position residual still counted as reached [m]."""
    rot_tolerance: float = 0.05
    """Largest inverse-kinematics orientation residual still counted as reached [rad]."""
    ik_iterations: int = 12
    """Largest number of Newton iterations per sample."""
    ik_damping: float = 1e-4
    """Damping of the least-squares inverse kinematics [1]."""
    posture_gain: float = 0.2
    """Null-space pull toward the posture per iteration [1]."""


@dataclass(frozen=True, kw_only=True)
class Feasibility:
    """The verdict on one strike trajectory."""

    feasible: bool
    """Whether the arm can follow the trajectory within its limits."""
    reason: str
    """Why not (empty when feasible)."""
    peak_speed_ratio: float
    """Largest joint speed over its limit along the trajectory."""
    peak_torque_ratio: float
    """Largest inverse-dynamics torque over its limit along the trajectory."""
    q_hit: np.ndarray
    """Joint positions at contact from the inverse kinematics, shape (7,) [rad]."""


def compute_feasibility(
    kin: ArenaKinematics,
    robot: int,
    q0,
    trajectory: StrikeTrajectory,
    *,
    posture=None,
    cfg: FeasibilityConfig | None = None,
) -> Feasibility:
    """Check `trajectory` for `robot` starting at joints `q0` (7,) [rad]."""
    check_robot(robot)
    cfg = cfg or FeasibilityConfig()
    q = np.asarray(q0, dtype=float).copy()
    if q.shape != (NQ,) or not np.isfinite(q).all():
        raise ValueError(f"`q0` must be 7 finite joint angles, got {q0!r}")
    posture = kin.ready_q if posture is None else np.asarray(posture, dtype=float)
    lo, hi = kin.lower + cfg.limit_margin, kin.upper - cfg.limit_margin
    strike = trajectory.strike
    if np.linalg.norm(strike.pos - kin.shoulders[robot]) > kin.reach:
        return Feasibility(
            feasible=False, reason="strike position out of reach", peak_speed_ratio=np.inf,
            peak_torque_ratio=np.inf, q_hit=q,
        )  # fmt: skip
    n = int(np.ceil(trajectory.duration / cfg.dt)) + 1
    times = np.arange(n) * cfg.dt
    pos, rot, _, _ = trajectory.sample(times)
    qs = np.empty((n, NQ))
    damping = cfg.ik_damping * np.eye(6)
    for k in range(n):
        for it in range(cfg.ik_iterations):
            p, r = kin.compute_paddle_transform(robot, q)
            err = np.concatenate([pos[k] - p, r @ compute_log(r.T @ rot[k])])
            if it > 0 and np.abs(err).max() < 1e-5:
                break
            jac = kin.compute_paddle_jacobian(robot, q)
            jjt = jac @ jac.T + damping
            step = jac.T @ np.linalg.solve(jjt, err)
            if it == 0:  # Redundancy: one null-space pull toward the posture per sample.
                null = np.eye(NQ) - jac.T @ np.linalg.solve(jjt, jac)
                step += null @ (cfg.posture_gain * (posture - q))
            q = np.clip(q + step, lo, hi)
        p, r = kin.compute_paddle_transform(robot, q)
        pos_res = float(np.linalg.norm(pos[k] - p))
        rot_res = float(np.linalg.norm(compute_log(r.T @ rot[k])))
        if pos_res > cfg.pos_tolerance or rot_res > cfg.rot_tolerance:
            return Feasibility(
                feasible=False,
                reason=f"not reachable at t={times[k]:.2f} s ({pos_res * 100:.1f} cm, "
                f"{np.degrees(rot_res):.1f} deg off)",
                peak_speed_ratio=np.inf, peak_torque_ratio=np.inf, q_hit=q,
            )  # fmt: skip
        qs[k] = q
    dq = np.gradient(qs, cfg.dt, axis=0)
    ddq = np.gradient(dq, cfg.dt, axis=0)
    speed_ratio = np.abs(dq) / kin.speed_limits
    torque = np.array([kin.compute_inverse_dynamics(robot, qs[k], dq[k], ddq[k]) for k in range(n)])
    torque_ratio = np.abs(torque) / kin.torque_limits
    peak_speed, peak_torque = float(speed_ratio.max()), float(torque_ratio.max())
    k_hit = min(int(round(trajectory.t_hit / cfg.dt)), n - 1)
    reason = ""
    if peak_speed > cfg.speed_margin:
        k, j = np.unravel_index(int(np.argmax(speed_ratio)), speed_ratio.shape)
        reason = f"joint {j + 1} at {peak_speed:.0%} of its speed limit at t={times[k]:.2f} s"
    elif peak_torque > cfg.torque_margin:
        k, j = np.unravel_index(int(np.argmax(torque_ratio)), torque_ratio.shape)
        reason = f"joint {j + 1} at {peak_torque:.0%} of its torque limit at t={times[k]:.2f} s"
    return Feasibility(
        feasible=not reason, reason=reason, peak_speed_ratio=peak_speed,
        peak_torque_ratio=peak_torque, q_hit=qs[k_hit].copy(),
    )  # fmt: skip


ROLLS = tuple(np.radians([0.0, 30.0, -30.0, 60.0, -60.0, 90.0, -90.0, 135.0, -135.0, 180.0]))
"""Rolls about the strike normal tried by `build_strike_plan`, in order [rad]."""


def build_strike_plan(
    kin: ArenaKinematics,
    robot: int,
    q0,
    start: PaddleState,
    strike: StrikeGoal,
    ready: PaddleState,
    *,
    trajectory_cfg: TrajectoryConfig | None = None,
    cfg: FeasibilityConfig | None = None,
    rolls: tuple[float, ...] = ROLLS,
) -> tuple[StrikeTrajectory, Feasibility]:
    """The first feasible trajectory to `strike` over the candidate `rolls` about its normal.

    Returns the feasible trajectory and its verdict, or the zero-roll trajectory and the
    verdict of the candidate that came closest (lowest peak speed and torque ratio).
    """
    best = None
    for roll in rolls:
        trajectory = build_strike_trajectory(start, strike, ready, trajectory_cfg, roll=roll)
        verdict = compute_feasibility(kin, robot, q0, trajectory, cfg=cfg)
        if verdict.feasible:
            return trajectory, verdict
        score = max(verdict.peak_speed_ratio, verdict.peak_torque_ratio)
        if best is None or score < best[0]:
            best = (score, trajectory, verdict)
        if verdict.reason == "strike position out of reach":
            break
    assert best is not None
    return best[1], best[2]
