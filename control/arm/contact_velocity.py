"""Joint velocity at contact: the paddle's linear velocity met, the rest of the arm's freedom spent.

At the strike pose the face centre must move at the planned paddle velocity (3 equations on 7
joint speeds); the spin about the normal is always free and the normal may tilt a little. Two
kinds of candidates:

* `compute_contact_velocities`: the speed-weighted pseudo-inverse around the mean approach
  velocity, least tilt first (cheap, smooth, what most strikes use).
* `compute_approach_velocity`: the joint velocity that minimises the largest ratio of the
  approach's peak speeds and accelerations to their budgets (a Chebyshev problem over the
  4-dimensional null space of the linear velocity, solved by Lawson's iteratively reweighted
  least squares), for ramp lengths fixed by the caller. Used when the first kind leaves the
  approach over budget.
"""

from __future__ import annotations

import math

import numpy as np

from control.arm.ik import compute_tangent_basis
from control.kinematics import ArenaKinematics
from control.linalg import solve_linear

_ANGLES = np.radians([0.0, 45.0, 90.0, 135.0])
_OCTAGON = np.stack([np.cos(_ANGLES), np.sin(_ANGLES)], axis=1)  # (4, 2) tangent directions
_COS_OCTAGON = math.cos(math.radians(22.5))


def compute_contact_velocities(
    kin: ArenaKinematics,
    robot: int,
    q_hit: np.ndarray,
    normal: np.ndarray,
    velocity: np.ndarray,
    dq_ref: np.ndarray,
    *,
    max_tilt_rate: float,
    max_residual: float,
    blends: int = 4,
) -> list[np.ndarray]:
    """Joint velocities (7,) at `q_hit` moving the face centre at `velocity` [m/s], least tilt
    first; empty when the pose is singular (twist error over `max_residual`).

    ``dq = dq_r + J_W^+ (b - A dq_r)``, ``J_W^+ = W^-1 A^T (A W^-1 A^T)^-1``,
    ``W = diag(1/v_max^2)``, for two task sets ``A``: the linear velocity plus a still `normal`
    (spin about it free), and the linear velocity alone; then `blends` mixes of the two (all with
    the same linear velocity) up to a tilt rate of the normal of `max_tilt_rate` [rad/s].
    """
    jac = kin.compute_paddle_jacobian(robot, q_hit)
    t1 = compute_tangent_basis(normal)
    tilt_rows = t1 @ jac[3:]  # (2, 7)
    still = np.vstack([jac[:3], tilt_rows])
    w_inv = kin.speed_limits**2
    out = []
    for a, b in ((still, np.r_[velocity, 0.0, 0.0]), (jac[:3], velocity)):
        aw = a * w_inv
        lam = np.linalg.solve(aw @ a.T + 1e-9 * np.eye(len(a)), b - a @ dq_ref)
        out.append(dq_ref + aw.T @ lam)
    dq_still, dq_free = out
    if float(np.abs(still @ dq_still - np.r_[velocity, 0.0, 0.0]).max()) > max_residual:
        return []
    tilt = float(np.linalg.norm(tilt_rows @ dq_free))
    top = min(1.0, max_tilt_rate / tilt) if tilt > 1e-9 else 0.0
    return [dq_still + x * (dq_free - dq_still) for x in np.linspace(0.0, top, blends)]


def compute_approach_velocity(
    kin: ArenaKinematics,
    robot: int,
    q_hit: np.ndarray,
    normal: np.ndarray,
    velocity: np.ndarray,
    *,
    displacement: np.ndarray,
    dq0: np.ndarray,
    duration: float,
    ramp_in: np.ndarray,
    ramp_out: np.ndarray,
    speed_max: np.ndarray,
    acc_max: np.ndarray,
    max_tilt_rate: float,
    iterations: int = 30,
) -> tuple[np.ndarray, float]:
    """Contact joint velocity (7,) [rad/s] with the least worst budget ratio of its approach.

    The approach is the ramp-cruise-ramp profile (`control.arm.joint_plan`) over `duration` [s]
    with each joint's ramps `ramp_in`, `ramp_out` (7,) [s], from velocity `dq0` to ``v1 = dq`` over `displacement`
    ``D`` [rad]. Its cruise ``vc = (D - dq0 Ta/2 - v1 Tb/2) / (T - Ta/2 - Tb/2)`` is affine in
    ``v1``, and so is every ratio it is judged by (per joint)::

        |v1| / v_max,  |vc| / v_max,  1.5 |vc - dq0| / (Ta a_max),  1.5 |v1 - vc| / (Tb a_max)

    plus the tilt rate of the normal along four directions 45 deg apart over
    ``max_tilt_rate cos(22.5 deg)`` (all <= 1 keeps the tilt rate within `max_tilt_rate`). With
    ``v1 = dq_p + N z`` (``J_p dq_p = velocity``, ``N`` a null-space basis of the linear-velocity
    Jacobian ``J_p``), the largest of these ratios is minimised over ``z`` by Lawson's algorithm.

    Returns:
        The joint velocity and its worst ratio (``<= 1``: this approach is within budget).
    """
    jac = kin.compute_paddle_jacobian(robot, q_hit)
    jp = jac[:3]
    tilt_rows = compute_tangent_basis(normal) @ jac[3:]  # (2, 7)
    # Particular solution (speed-weighted) and null-space basis of the linear velocity.
    w_inv = kin.speed_limits**2
    jw = jp * w_inv
    dq_p = jw.T @ np.linalg.solve(jw @ jp.T + 1e-9 * np.eye(3), velocity)
    null = np.linalg.svd(jp)[2][3:].T  # (7, 4)
    T = float(duration)
    ta, tb = np.asarray(ramp_in, dtype=float), np.asarray(ramp_out, dtype=float)
    cruise = T - 0.5 * ta - 0.5 * tb
    # vc = c0 + c1 v1 (per joint): c0 = (D - dq0 Ta/2) / T', c1 = -Tb / (2 T').
    c0 = (displacement - 0.5 * ta * dq0) / cruise
    c1 = -0.5 * tb / cruise
    # Rows r = G v1 - h, stacked (each a ratio), with v1 = dq_p + null z.
    eye = np.eye(len(speed_max))
    inv_v, k_in, k_out = 1.0 / speed_max, 1.5 / (ta * acc_max), 1.5 / (tb * acc_max)
    g = np.vstack(
        [
            eye * inv_v[:, None],
            eye * (c1 * inv_v)[:, None],
            eye * (c1 * k_in)[:, None],
            eye * ((1.0 - c1) * k_out)[:, None],
            _OCTAGON @ tilt_rows * (1.0 / (_COS_OCTAGON * max_tilt_rate)),
        ]
    )
    h = np.concatenate([np.zeros_like(c0), -c0 * inv_v, (dq0 - c0) * k_in, c0 * k_out, np.zeros(4)])
    m = g @ null
    c = h - g @ dq_p
    weights = np.full(len(c), 1.0 / len(c))
    best_z, best = np.zeros(null.shape[1]), float(np.abs(c).max())
    reg = 1e-12 * np.eye(null.shape[1])
    for _ in range(iterations):
        mw = m.T * weights
        z = solve_linear(mw @ m + reg, mw @ c)
        r = np.abs(m @ z - c)
        worst = float(r.max())
        if worst < best:
            best, best_z = worst, z
        weights = weights * r
        total = float(weights.sum())
        if total <= 1e-15:
            break
        weights /= total
    return dq_p + null @ best_z, best
