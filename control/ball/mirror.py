"""Closed forms of a shot: launch velocity to a target, the mirror law, the paddle's orientation.

With g the gravity vector and e the paddle restitution:

- launch velocity for flight time T from ``p`` to ``p*``: ``v_out = (p* - p)/T - g T/2``; the
  minimum-speed shot has ``T* = sqrt(2 |p* - p| / |g|)``;
- mirror law (frictionless, heavy paddle): ``n = (v_out - v_in)/|v_out - v_in|``, paddle speed along
  n ``s = (v_out.n + e v_in.n)/(1 + e)``. With the identified tangential retention ``c_t`` and the
  spin term of `ImpactModel`, ``n`` is along ``v_out - c_t v_in - (1 - c_t) r w x n`` (c_t = 1, w = 0
  is the frictionless law). A paddle on an arm gives way a little during the contact (the arm's
  effective mass is finite): it moves faster by ``give (v_out - v_in).n`` to make up for it.
"""

from __future__ import annotations

import math

import numpy as np

from control.linalg import cross3
from control.rotations import compute_mat_to_quat


def compute_launch_velocity(start, target, flight_time: float, g_vec) -> np.ndarray:
    """Velocity that carries a ballistic point from `start` to `target` in `flight_time` [m/s]."""
    return (np.asarray(target) - np.asarray(start)) / flight_time - 0.5 * np.asarray(
        g_vec
    ) * flight_time


def compute_min_speed_time(start, target, gravity: float) -> float:
    """Flight time of the minimum-speed shot, ``sqrt(2 |dp| / g)`` [s] (``nan`` without gravity)."""
    if gravity <= 0:
        return math.nan
    return math.sqrt(2.0 * float(np.linalg.norm(np.subtract(target, start))) / gravity)


def compute_mirror_law(
    v_in, v_out, restitution: float, tangential: float = 1.0, spin_term=None, give: float = 0.0
):
    """Paddle normal and normal speed that turn `v_in` into `v_out`.

    Args:
        v_in: Ball velocity before the impact [m/s].
        v_out: Wanted ball velocity after it [m/s].
        restitution: Paddle restitution e.
        tangential: Tangential retention c_t (1 for a frictionless paddle).
        spin_term: ``(1 - c_t) r w x n`` from the previous estimate of n [m/s] (``None``: zero).
        give: How much the paddle gives way during the contact, as a fraction of the ball's
            normal velocity change (`ImpactModel.give`): the paddle moves that much faster.

    Returns:
        (n, s): the unit normal (pointing at the incoming ball) and the paddle speed along it [m/s];
        ``(None, nan)`` when ``v_out`` equals the retained incoming velocity.
    """
    v_in, v_out = np.asarray(v_in, dtype=float), np.asarray(v_out, dtype=float)
    d = v_out - tangential * v_in
    if spin_term is not None:
        d = d - spin_term
    norm = float(np.linalg.norm(d))
    if norm < 1e-9:
        return None, math.nan
    n = d / norm
    s = (float(v_out @ n) + restitution * float(v_in @ n)) / (1.0 + restitution)
    return n, s + give * float((v_out - v_in) @ n)


def compute_face_wxyz(normal, reference_wxyz=(1.0, 0.0, 0.0, 0.0)) -> np.ndarray:
    """Paddle orientation (w, x, y, z) with z along `normal`, rotated least about it from the
    reference frame: x is the reference x projected onto the face plane."""
    w, x, y, z = reference_wxyz
    ref_x = np.array([1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)])
    n = np.asarray(normal, dtype=float)
    ax = ref_x - (ref_x @ n) * n
    if np.linalg.norm(ax) < 1e-6:
        ref_y = np.array([2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)])
        ax = ref_y - (ref_y @ n) * n
    ax /= np.linalg.norm(ax)
    R = np.column_stack([ax, cross3(n, ax), n])
    return compute_mat_to_quat(R)
