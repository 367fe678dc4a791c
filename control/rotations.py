"""Rotations in numpy: unit quaternions (w, x, y, z), rotation matrices and rotation vectors.

Pinocchio stays in `control.kinematics`; the rest of `control` uses these small helpers. Every
function accepts a single value or a stack (leading axes) unless stated.
"""

from __future__ import annotations

import numpy as np

_SMALL = 1e-9


def _skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrices ``[v]x`` of vectors `v`, shape (..., 3) -> (..., 3, 3)."""
    v = np.asarray(v, dtype=float)
    out = np.zeros((*v.shape[:-1], 3, 3))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


def compute_quat_to_mat(wxyz: np.ndarray) -> np.ndarray:
    """Rotation matrices of quaternions `wxyz` (normalised here), shape (..., 4) -> (..., 3, 3)."""
    q = np.asarray(wxyz, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    out = np.empty((*q.shape[:-1], 3, 3))
    out[..., 0, 0] = 1 - 2 * (y * y + z * z)
    out[..., 0, 1] = 2 * (x * y - w * z)
    out[..., 0, 2] = 2 * (x * z + w * y)
    out[..., 1, 0] = 2 * (x * y + w * z)
    out[..., 1, 1] = 1 - 2 * (x * x + z * z)
    out[..., 1, 2] = 2 * (y * z - w * x)
    out[..., 2, 0] = 2 * (x * z - w * y)
    out[..., 2, 1] = 2 * (y * z + w * x)
    out[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return out


def compute_mat_to_quat(rot: np.ndarray) -> np.ndarray:
    """Quaternion (w, x, y, z) with w >= 0 of one rotation matrix (3, 3)."""
    r = np.asarray(rot, dtype=float)
    tr = np.trace(r)
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = np.array(
            [0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s]
        )
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(max(1.0 + r[i, i] - r[j, j] - r[k, k], _SMALL))
        q = np.empty(4)
        q[0] = (r[k, j] - r[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (r[j, i] + r[i, j]) / s
        q[1 + k] = (r[k, i] + r[i, k]) / s
    q /= np.linalg.norm(q)
    return q if q[0] >= 0 else -q


def compute_exp(rotvec: np.ndarray) -> np.ndarray:
    """Rotation matrices ``exp([r]x)`` of rotation vectors `r` [rad], shape (..., 3) -> (..., 3, 3)."""
    r = np.asarray(rotvec, dtype=float)
    theta = np.linalg.norm(r, axis=-1)[..., None, None]
    small = theta < 1e-6
    safe = np.where(small, 1.0, theta)
    a = np.where(small, 1.0 - theta**2 / 6.0, np.sin(safe) / safe)
    b = np.where(small, 0.5 - theta**2 / 24.0, (1.0 - np.cos(safe)) / safe**2)
    k = _skew(r)
    return np.eye(3) + a * k + b * (k @ k)


def compute_angle(rot_a: np.ndarray, rot_b: np.ndarray) -> np.ndarray:
    """Angle of the rotation between frames `rot_a` and `rot_b` [rad], shape (..., 3, 3) -> (...)."""
    rel = np.einsum("...ji,...jk->...ik", rot_a, rot_b)
    cos = np.clip((np.trace(rel, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    return np.arccos(cos)
