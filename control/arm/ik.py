"""Inverse kinematics of a strike pose: paddle face centre and face normal, roll free.

Damped least squares on position and normal, with the redundant directions (roll about the
normal, elbow) spent on a secondary objective in the null space::

    A   = [J_p; -[n]x J_w]                    (6, 7), rank 5: d n / dq = (J_w columns) x n
    e   = [p* - p(q); n* - n(q)]
    dq  = s + A^T (A A^T + lambda I)^-1 (e - A s)
    s   = k W (q_ref - q) + limit push

``W`` weighs each joint by the inverse square of its speed limit, raised for the joint with the
longest travel time (so the pose is near `q_ref` in *time*: a min-max of the joints' travel
times, which is what bounds a fast approach), and joints inside `IkConfig.limit_zone` of a limit
are pushed back. Several seeds are tried by the caller; the best converged one wins.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from control.kinematics import NQ, ArenaKinematics
from control.linalg import clip, cross3, solve_linear


@dataclass(frozen=True, kw_only=True)
class IkConfig:
    """Tolerances and gains of the strike inverse kinematics."""

    iterations: int = 40
    """Largest number of iterations per seed."""
    give_up: int = 24
    """A seed not converged after this many iterations is given up (converged seeds go on
    settling up to `iterations`)."""
    pos_tolerance: float = 1e-4
    """Position error below which a seed has converged [m]."""
    angle_tolerance: float = 1e-3
    """Normal error below which a seed has converged [rad]."""
    damping: float = 1e-4
    """Least-squares damping ``lambda`` [m^2]."""
    max_step: float = 0.4
    """Largest joint change per iteration [rad]."""
    null_gain: float = 0.3
    """Fraction of the secondary objective applied per iteration."""
    limit_margin: float = 0.1
    """Solutions stay this far inside the joint position limits [rad]."""
    limit_zone: float = 0.35
    """Joints closer than this to a limit are pushed back in the null space [rad]."""
    limit_weight: float = 2.0
    """Weight of the limit push against the travel term."""
    settle_iterations: int = 6
    """Extra iterations after convergence, to let the null-space objective settle."""
    minmax_gain: float = 16
    """Extra pull on the joint with the longest travel time (approximates a min-max of the
    joints' travel times) [1]."""
    angle_weight: float = 0.1
    """Lever that turns the normal's angle error into the residual's length [m/rad]."""
    stall_ratio: float = 0.9
    """A seed whose error (position and normal, squared) shrinks to no less than this fraction
    of the last iteration's while its joints moved less than `stall_step` has gone as far as it
    goes: within `near_pos` and `near_angle` it counts as converged (the damping and the
    secondary objective hold it a little off the tolerances); farther, after `stall_after`
    iterations, it is given up."""
    stall_step: float = 0.05
    """Largest joint change of the last iteration of a seed that stalls [rad] (a seed turning
    its paddle over at `max_step` per iteration is still on its way)."""
    stall_after: int = 8
    """Iterations before a far seed that stalls is given up."""
    near_pos: float = 1e-3
    """Position error within which a stalled seed has converged [m]."""
    near_angle: float = 1e-2
    """Normal error within which a stalled seed has converged [rad]."""


def compute_tangent_basis(n: np.ndarray) -> np.ndarray:
    """Two unit vectors (rows) orthogonal to unit `n` and to each other, shape (2, 3)."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.8 else np.array([0.0, 1.0, 0.0])
    t1 = cross3(n, helper)
    t1 /= math.sqrt(t1 @ t1)
    return np.stack([t1, cross3(n, t1)])


def _normal_error(n: np.ndarray, goal: np.ndarray) -> tuple[np.ndarray, float]:
    """Rotation vector taking `n` onto `goal` (angle * axis), and the angle [rad]."""
    axis = cross3(n, goal)
    sin = math.sqrt(axis @ axis)
    angle = math.atan2(sin, float(n @ goal))
    if sin < 1e-12:
        if angle < 1e-6:
            return np.zeros(3), 0.0
        axis = compute_tangent_basis(n)[0]  # Antiparallel: any axis orthogonal to n.
        return axis * angle, angle
    return axis * (angle / sin), angle


def compute_pose_ik(
    kin: ArenaKinematics,
    robot: int,
    face_pos: np.ndarray,
    normal: np.ndarray,
    q_seed: np.ndarray,
    *,
    q_ref: np.ndarray,
    cfg: IkConfig,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Solutions from several seeds: joints (B, 7) [rad], position errors (B,) [m] and normal
    errors (B,) [rad].

    Each row is solved on its own (`_solve_row`): it stops after its own convergence plus
    `IkConfig.settle_iterations`, or after `IkConfig.iterations`. Inputs are trusted (checked by
    the caller): `face_pos` (B, 3) [m], unit `normal` (B, 3), `q_seed` (B, 7) and `q_ref` (7,)
    [rad].
    """
    lo, hi = kin.lower + cfg.limit_margin, kin.upper - cfg.limit_margin
    zone = (kin.lower + cfg.limit_zone, kin.upper - cfg.limit_zone)
    inv_speed = 1.0 / kin.speed_limits
    weight = (kin.speed_limits.min() * inv_speed) ** 2 * (cfg.null_gain / (1.0 + cfg.minmax_gain))
    damp = cfg.damping * np.eye(6)
    rows = len(q_seed)
    q = clip(q_seed, lo, hi)
    pos_err, angle = np.empty(rows), np.empty(rows)
    for row in range(rows):
        q[row] = _solve_row(
            kin, robot, face_pos[row], normal[row], q[row], q_ref,
            limits=(lo, hi), zone=zone, inv_speed=inv_speed, weight=weight, damp=damp, cfg=cfg,
        )  # fmt: skip
        p_row, rot = kin.compute_paddle_transform(robot, q[row])
        pos_err[row] = np.linalg.norm(face_pos[row] - p_row)
        angle[row] = _normal_error(rot[:, 2], normal[row])[1]
    return q, pos_err, angle


def _solve_row(
    kin: ArenaKinematics,
    robot: int,
    goal_p: np.ndarray,
    goal_n: np.ndarray,
    q: np.ndarray,
    q_ref: np.ndarray,
    *,
    limits: tuple[np.ndarray, np.ndarray],
    zone: tuple[np.ndarray, np.ndarray],
    inv_speed: np.ndarray,
    weight: np.ndarray,
    damp: np.ndarray,
    cfg: IkConfig,
) -> np.ndarray:
    """The joints (7,) that one seed `q` (inside `limits`) reaches for face centre `goal_p` and
    normal `goal_n`: the iteration of the module docstring with `IkConfig`'s stopping rules.
    `weight` is the travel term's per-joint weight, `damp` ``lambda I`` (6, 6)."""
    lo, hi = limits
    zone_lo, zone_hi = zone
    push_gain, minmax_gain, max_step = (
        cfg.null_gain * cfg.limit_weight,
        cfg.minmax_gain,
        cfg.max_step,
    )
    tol_pos, tol_n = cfg.pos_tolerance**2, cfg.angle_tolerance**2
    near_pos, near_n = cfg.near_pos**2, cfg.near_angle**2
    a = np.empty((6, NQ))
    a_pos, a_rot = a[:3], a[3:]
    e = np.empty(6)
    e_pos, e_rot = e[:3], e[3:]
    skew = np.zeros((3, 3))  # -[n]x, so that d n / dq = (J_w columns) x n = skew J_w.
    sub, absolute, max_reduce = np.subtract, np.abs, np.maximum.reduce
    frame = kin.compute_paddle_frame
    last = moved = math.inf  # The squared error at the last iteration, and its joint change.
    settle = 0  # Iterations since convergence.
    for it in range(cfg.iterations):
        if it == cfg.give_up and not settle:
            break
        p, rot, jac = frame(robot, q)
        n = rot[:, 2]
        sub(goal_p, p, out=e_pos)
        sub(goal_n, n, out=e_rot)
        e0, e1, e2, e3, e4, e5 = e.tolist()
        sq_pos, sq_n = e0 * e0 + e1 * e1 + e2 * e2, e3 * e3 + e4 * e4 + e5 * e5
        total = sq_pos + sq_n
        stalled = total >= cfg.stall_ratio * last and moved < cfg.stall_step
        last = total
        if (sq_pos < tol_pos and sq_n < tol_n) or (sq_pos < near_pos and sq_n < near_n and stalled):
            settle += 1
        elif it >= cfg.stall_after and stalled and not settle:
            break
        if settle > cfg.settle_iterations:
            break
        n0, n1, n2 = n.tolist()
        skew[0, 1], skew[0, 2], skew[1, 2] = n2, -n1, n0
        skew[1, 0], skew[2, 0], skew[2, 1] = -n2, n1, -n0
        a_pos[...] = jac[:3]
        np.matmul(skew, jac[3:], out=a_rot)
        # max(zone_lo - q, 0) - max(q - zone_hi, 0), exactly (zone_hi - q = -(q - zone_hi)).
        push = clip(q, zone_lo, zone_hi)
        push -= q
        push *= push_gain
        to_ref = q_ref - q
        r = absolute(to_ref)
        r *= inv_speed
        r /= max_reduce(r).item() + 1e-9
        secondary = r**4
        secondary *= minmax_gain
        secondary += 1.0
        secondary *= weight
        secondary *= to_ref
        secondary += push
        # dq = s + A^T (A A^T + lambda)^-1 (e - A s): the task step plus s projected on A's null space.
        gram = a @ a.T
        gram += damp
        e -= a @ secondary
        step = solve_linear(gram, e) @ a
        step += secondary
        biggest = max_reduce(absolute(step)).item()
        if biggest > max_step:
            step *= max_step / biggest
            biggest = max_step
        moved = biggest
        step += q
        q = clip(step, lo, hi)
    return q


def compute_seeds(kin: ArenaKinematics, robot: int, face_pos: np.ndarray, q0: np.ndarray) -> list:
    """Seeds for `compute_pose_ik`: the current joints, the same turned toward the target about
    the base axis (joint 1), and the ready pose turned likewise."""
    shoulder = kin.shoulders[robot]
    p0, _ = kin.compute_paddle_transform(robot, q0)
    turn = math.atan2(face_pos[1] - shoulder[1], face_pos[0] - shoulder[0]) - math.atan2(
        p0[1] - shoulder[1], p0[0] - shoulder[0]
    )
    turn = (turn + math.pi) % (2 * math.pi) - math.pi
    turned = q0.copy()
    turned[0] += turn
    ready = kin.ready_q.copy()
    p_ready, _ = kin.compute_paddle_transform(robot, ready)
    ready[0] += (
        math.atan2(face_pos[1] - shoulder[1], face_pos[0] - shoulder[0])
        - math.atan2(p_ready[1] - shoulder[1], p_ready[0] - shoulder[0])
        + math.pi
    ) % (2 * math.pi) - math.pi
    return [q0, turned, ready]
