"""Linear solves, clips and cross products in numpy for the control and planning hot paths:
numpy's own kernels (or its own arithmetic) without the Python checks and dispatch around them."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def _solve_checked(a: np.ndarray, b: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """`solve_linear` through the public API (when numpy's private gufunc is not there)."""
    x = np.linalg.solve(a, b[..., None])[..., 0]
    if out is None:
        return x
    out[...] = x
    return out


# solve_linear(a, b, out=None): x with ``a x = b`` for stacks of square matrices a (..., m, m) and
# vectors b (..., m). The gufunc behind np.linalg.solve, without its ~3 us of Python checks per
# call; a singular `a` gives NaN (and a RuntimeWarning) instead of LinAlgError.
solve_linear: Callable[..., np.ndarray]
try:
    from numpy.linalg._umath_linalg import solve1 as solve_linear
except ImportError:  # pragma: no cover - numpy layout change
    solve_linear = _solve_checked


def _clip_checked(
    x: np.ndarray, lo: np.ndarray, hi: np.ndarray, out: np.ndarray | None = None
) -> np.ndarray:
    """`clip` through the public API (when numpy's ufunc is not there)."""
    return np.clip(x, lo, hi, out=out)


# clip(x, lo, hi, out=None): ``min(max(x, lo), hi)`` elementwise, NaN in `x` kept (NaN-propagating
# like np.maximum and np.minimum, unlike np.fmax and np.fmin). The ufunc behind np.clip, without
# its ~2 us of Python dispatch; one pass instead of np.maximum then np.minimum.
clip: Callable[..., np.ndarray] = _clip_checked
try:
    from numpy._core import umath as _umath

    clip = getattr(_umath, "clip", _clip_checked)
except ImportError:  # pragma: no cover - numpy layout change
    pass


def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of two 3-vectors, shape (3,): ``np.cross``'s arithmetic for 3-vectors (the
    same products and differences, so the same result bit for bit) without its ~40 us of
    checks and broadcasting."""
    a0, a1, a2 = a
    b0, b1, b2 = b
    return np.array((a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0))
