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


# Entries (row-major index) of the skew matrix [n]x with n's component and sign at each.
_SKEW_TO = np.array([1, 2, 3, 5, 6, 7])
_SKEW_FROM = np.array([2, 1, 2, 0, 1, 0])
_SKEW_SIGN = np.array([1.0, -1.0, -1.0, 1.0, 1.0, -1.0])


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
    """Solutions from several seeds at once: joints (B, 7) [rad], position errors (B,) [m] and
    normal errors (B,) [rad].

    Each row is solved as on its own (the same arithmetic, so the same result bit for bit): a
    row stops after its own convergence plus `IkConfig.settle_iterations`, or after
    `IkConfig.iterations`. Inputs are trusted (checked by the caller): `face_pos` (B, 3) [m],
    unit `normal` (B, 3), `q_seed` (B, 7) and `q_ref` (7,) [rad].
    """
    lo, hi = kin.lower + cfg.limit_margin, kin.upper - cfg.limit_margin
    zone_lo, zone_hi = kin.lower + cfg.limit_zone, kin.upper - cfg.limit_zone
    inv_speed = 1.0 / kin.speed_limits
    weight = (kin.speed_limits.min() * inv_speed) ** 2 * (cfg.null_gain / (1.0 + cfg.minmax_gain))
    push_gain, minmax_gain = cfg.null_gain * cfg.limit_weight, cfg.minmax_gain
    rows = len(q_seed)
    q = clip(q_seed, lo, hi)
    damp = cfg.damping * np.eye(6)
    a = np.empty((rows, 6, NQ))
    a_pos, a_rot = a[:, :3], a[:, 3:]
    jac = np.empty((rows, 6, NQ))
    p, n = np.empty((rows, 3)), np.empty((rows, 3))
    e = np.empty((rows, 6))
    e_pos, e_rot = e[:, :3], e[:, 3:]
    skew = np.zeros((rows, 3, 3))
    skew_flat, skew_entries = skew.reshape(rows, 9), np.empty((rows, 6))
    e_sq = np.empty((rows, 6))
    tol_pos, tol_n = cfg.pos_tolerance**2, cfg.angle_tolerance**2
    near_pos, near_n = cfg.near_pos**2, cfg.near_angle**2
    last = np.full(rows, np.inf)  # Each seed's squared error at the last iteration,
    moved = np.full(rows, np.inf)  # and its largest joint change then.
    max_step = cfg.max_step
    settle = np.zeros(rows, dtype=int)
    active = np.ones(rows, dtype=bool)
    sub, mm = np.subtract, np.matmul
    # The reductions behind ndarray.sum and .max, without their Python wrappers.
    add_reduce, max_reduce = np.add.reduce, np.maximum.reduce
    frame = kin.compute_paddle_frame
    for it in range(cfg.iterations):
        if it == cfg.give_up:
            active &= settle > 0
        for i in np.flatnonzero(active).tolist():  # Python ints: the cheapest indexing.
            p[i], rot, jac[i] = frame(robot, q[i])
            n[i] = rot[:, 2]
        sub(face_pos, p, out=e_pos)
        sub(normal, n, out=e_rot)
        sq = add_reduce(np.multiply(e, e, out=e_sq).reshape(rows, 2, 3), axis=2)
        total = sq[:, 0] + sq[:, 1]
        stalled = (total >= cfg.stall_ratio * last) & (moved < cfg.stall_step)
        last = total
        near = (sq[:, 0] < near_pos) & (sq[:, 1] < near_n)
        settle += (((sq[:, 0] < tol_pos) & (sq[:, 1] < tol_n)) | (near & stalled)) & active
        if it >= cfg.stall_after:
            active &= (settle > 0) | ~stalled
        active &= settle <= cfg.settle_iterations
        if not active.any():
            break
        # d n / dq = (J_w columns) x n = -[n]x J_w.
        np.multiply(n[:, _SKEW_FROM], _SKEW_SIGN, out=skew_entries)
        skew_flat[:, _SKEW_TO] = skew_entries
        a_pos[...] = jac[:, :3]
        mm(skew, jac[:, 3:], out=a_rot)
        # max(zone_lo - q, 0) - max(q - zone_hi, 0), exactly (zone_hi - q = -(q - zone_hi)).
        push = clip(q, zone_lo, zone_hi)
        push -= q
        to_ref = q_ref - q
        r = np.abs(to_ref) * inv_speed
        r /= max_reduce(r, axis=1, keepdims=True) + 1e-9
        secondary = weight * (1.0 + minmax_gain * r**4) * to_ref
        secondary += push_gain * push
        # dq = s + A^T (A A^T + lambda)^-1 (e - A s): the task step plus s projected on A's null space.
        a_t = a.transpose(0, 2, 1)
        task = solve_linear(a @ a_t + damp, e - (a @ secondary[:, :, None])[:, :, 0])
        step = secondary + (a_t @ task[:, :, None])[:, :, 0]
        biggest = max_reduce(np.abs(step), axis=1)
        step *= np.where(biggest > max_step, max_step / biggest, 1.0)[:, None]  # (x 1 is exact)
        moved = np.minimum(biggest, max_step)
        np.copyto(q, clip(q + step, lo, hi), where=active[:, None])
    pos_err, angle = np.empty(rows), np.empty(rows)
    for row in range(rows):
        p_row, rot = kin.compute_paddle_transform(robot, q[row])
        pos_err[row] = np.linalg.norm(face_pos[row] - p_row)
        angle[row] = _normal_error(rot[:, 2], normal[row])[1]
    return q, pos_err, angle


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
