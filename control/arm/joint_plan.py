"""Joint-space reference of one arm: piecewise quintic polynomials in time, and how to build them.

A `JointPlan` is a list of knots ``t_0 < t_1 < ... < t_K`` and on each interval one quintic per
joint, ``q(t) = sum_i c_i (t - t_k)^i``, joined with continuous position, velocity and
acceleration. Pieces are quintic Hermite segments between boundary states ``(q, dq, ddq)``.

The building block of a motion is the *ramp-cruise-ramp* profile (`compute_ramp_profile`): the
joint velocity goes from ``v0`` to a cruise velocity ``vc`` along a cubic smoothstep over ``Ta``,
holds ``vc``, then goes to ``v1`` over ``Tb`` (acceleration zero at every knot, peak
``1.5 |dv| / T_ramp``). With the displacement ``D`` fixed::

    D = v0 Ta/2 + vc (T - Ta/2 - Tb/2) + v1 Tb/2

so ``vc`` is linear in ``D``; each joint picks its own ramp lengths from a grid to stay within its
speed and acceleration budget (a speed-bound joint wants a short first ramp and no last one, an
acceleration-bound joint long ramps), and the plan's pieces are cut at every joint's knots.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field

import numpy as np

from control.kinematics import NQ, ArenaKinematics

_RAMP_FRACTIONS = np.array([0.06, 0.09, 0.13, 0.18, 0.24, 0.31, 0.4, 0.5])
_FA, _FB = np.meshgrid(_RAMP_FRACTIONS, _RAMP_FRACTIONS, indexing="ij")
_GRID_IN, _GRID_OUT = (f[_FA + _FB <= 1.0 + 1e-9][:, None] for f in (_FA, _FB))
"""The grid of (first, last) ramp fractions whose sum is at most 1, as columns (c, 1)."""
_DERIV1 = np.arange(1, 6, dtype=float)
_DERIV2 = np.arange(2, 6, dtype=float) * np.arange(1, 5, dtype=float)


def compute_quintic(q0, v0, a0, q1, v1, a1, duration) -> np.ndarray:
    """Coefficients (6, n) of the quintic from state (`q0`, `v0`, `a0`) to (`q1`, `v1`, `a1`).

    ``q(s) = sum_i c[i] s^i`` for ``s`` in ``[0, duration]`` [s]; every argument has shape (n,).
    Stacks of m quintics at once: states of shape (m, n), `duration` a sequence of m floats; the
    coefficients then have shape (m, 6, n).
    """
    q0, v0, a0, q1, v1, a1 = (np.asarray(x, dtype=float) for x in (q0, v0, a0, q1, v1, a1))
    if q0.ndim == 1:
        return _quintic(q0, v0, a0, q1, v1, a1, *_powers(float(duration)))
    powers = np.array([_powers(float(t)) for t in duration]).T[:, :, None]  # (5, m, 1)
    return np.stack(_quintic(q0, v0, a0, q1, v1, a1, *powers), axis=1)


def _powers(T: float) -> tuple[float, float, float, float, float]:
    """``T, T^2, 2 T^3, 2 T^4, 2 T^5`` in Python floats (the same values for one or many)."""
    return T, T**2, 2 * T**3, 2 * T**4, 2 * T**5


def _quintic(q0, v0, a0, q1, v1, a1, T, T2, T3x2, T4x2, T5x2):
    d = q1 - q0
    return [
        q0,
        v0,
        0.5 * a0,
        (20 * d - (8 * v1 + 12 * v0) * T - (3 * a0 - a1) * T2) / T3x2,
        (-30 * d + (14 * v1 + 16 * v0) * T + (3 * a0 - 2 * a1) * T2) / T4x2,
        (12 * d - 6 * (v1 + v0) * T - (a0 - a1) * T2) / T5x2,
    ]


@dataclass(frozen=True, kw_only=True, eq=False)
class JointPlan:
    """Immutable joint-space reference of one arm (stored in match snapshots).

    Before `t_start` the plan gives its start state; after `t_end` it holds its final ``q`` with
    ``dq = ddq = 0`` (every plan ends at rest).
    """

    robot: int
    """The arm (0-3)."""
    t_start: float
    """Start of the plan [s] (sim time)."""
    t_hit: float | None
    """Contact time for strikes [s], ``None`` for plain moves."""
    t_end: float
    """End of the plan [s]; after it the plan holds its final ``q`` at rest."""
    knots: np.ndarray = field(repr=False)
    """Piece boundaries, shape (K + 1,) [s] (``knots[0] == t_start``, ``knots[-1] == t_end``)."""
    coeffs: np.ndarray = field(repr=False)
    """Quintic coefficients of each piece in local time, shape (K, 6, 7) [rad, rad/s^i]."""

    def __post_init__(self) -> None:
        knots = np.array(self.knots, dtype=float)
        coeffs = np.array(self.coeffs, dtype=float)
        if knots.ndim != 1 or coeffs.shape != (knots.size - 1, 6, NQ) or knots.size < 2:
            raise ValueError(f"bad plan shapes: knots {knots.shape}, coeffs {coeffs.shape}")
        if not (np.isfinite(knots).all() and np.isfinite(coeffs).all()):
            raise ValueError("plan knots and coefficients must be finite")
        if np.any(np.diff(knots) < 0):
            raise ValueError("plan knots must be non-decreasing")
        # (K, 3, 6, 7): value, first and second derivative coefficients, for one product per sample.
        stacked = np.zeros((coeffs.shape[0], 3, 6, NQ))
        stacked[:, 0] = coeffs
        stacked[:, 1, :5] = coeffs[:, 1:] * _DERIV1[:, None]
        stacked[:, 2, :4] = coeffs[:, 2:] * _DERIV2[:, None]
        final = np.zeros((3, NQ))
        final[0] = stacked[-1, 0].T @ (float(knots[-1] - knots[-2]) ** np.arange(6))
        for arr in (knots, coeffs, stacked, final):
            arr.flags.writeable = False
        object.__setattr__(self, "knots", knots)
        object.__setattr__(self, "coeffs", coeffs)
        object.__setattr__(self, "_stacked", stacked)
        object.__setattr__(self, "_final", final)
        object.__setattr__(self, "_knot_list", knots.tolist())

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Reference joint positions [rad], velocities [rad/s] and accelerations [rad/s^2] at `t`."""
        out = np.empty((3, NQ))
        self.sample_into(t, out)
        return out[0], out[1], out[2]

    def sample_into(self, t: float, out: np.ndarray) -> None:
        """Write ``(q, dq, ddq)`` at time `t` [s] into `out`, shape (3, 7) (no allocation)."""
        knots = self._knot_list  # type: ignore[attr-defined]
        if t >= knots[-1]:
            out[:] = self._final  # type: ignore[attr-defined]
            return
        k = max(bisect.bisect_right(knots, t) - 1, 0)
        s = max(t - knots[k], 0.0)
        s2 = s * s
        powers = np.array((1.0, s, s2, s2 * s, s2 * s2, s2 * s2 * s))
        np.matmul(powers, self._stacked[k], out=out)  # type: ignore[attr-defined]

    def sample_many(self, times) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """`sample` at each of `times` (n,): arrays of shape (n, 7) each."""
        times = np.asarray(times, dtype=float).reshape(-1)
        knots = self.knots
        k = np.maximum(np.searchsorted(knots, times, side="right") - 1, 0)
        k = np.minimum(k, len(knots) - 2)
        s = np.maximum(times - knots[k], 0.0)[:, None]
        s2 = s * s
        powers = np.hstack((np.ones_like(s), s, s2, s2 * s, s2 * s2, s2 * s2 * s))  # (n, 6)
        # One (1, 6) x (6, 7) product per sample and derivative, as `sample_into` makes it.
        out = np.matmul(powers[:, None, None, :], self._stacked[k])[:, :, 0]  # type: ignore[attr-defined]
        out[times >= knots[-1]] = self._final  # type: ignore[attr-defined]
        return out[:, 0], out[:, 1], out[:, 2]


def build_joint_plan(
    robot: int, t_start: float, pieces: list[tuple[float, np.ndarray]], t_hit: float | None = None
) -> JointPlan:
    """A `JointPlan` from consecutive ``(duration [s], coefficients (6, 7))`` pieces."""
    pieces = [(d, c) for d, c in pieces if d > 1e-9]
    knots = t_start + np.concatenate([[0.0], np.cumsum([d for d, _ in pieces])])
    return JointPlan(
        robot=robot,
        t_start=float(t_start),
        t_hit=t_hit,
        t_end=float(knots[-1]),
        knots=knots,
        coeffs=np.stack([c for _, c in pieces]),
    )


@dataclass(frozen=True, kw_only=True)
class RampProfile:
    """A ramp-cruise-ramp motion of all joints over one duration."""

    duration: float
    """Total time [s]."""
    ramp_in: np.ndarray
    """Length of each joint's first ramp ``Ta``, shape (7,) [s]."""
    ramp_out: np.ndarray
    """Length of each joint's last ramp ``Tb``, shape (7,) [s]."""
    cruise: np.ndarray
    """Cruise velocity of each joint, shape (7,) [rad/s]."""
    speed_ratio: np.ndarray
    """Peak speed over its budget, per joint, shape (7,)."""
    acc_ratio: np.ndarray
    """Peak acceleration over its budget, per joint, shape (7,)."""

    @property
    def ratio(self) -> float:
        """Largest of all speed and acceleration ratios (<= 1: within budget)."""
        return float(max(self.speed_ratio.max(), self.acc_ratio.max()))


def compute_ramp_profile(
    q0, v0, q1, v1, duration: float, speed_max: np.ndarray, acc_max: np.ndarray
) -> RampProfile:
    """The ramp-cruise-ramp profile from (`q0`, `v0`) to (`q1`, `v1`) over `duration` [s].

    Per joint, among the grid of ramp lengths keeping it within `speed_max` [rad/s] and `acc_max`
    [rad/s^2], the one with the lowest peak acceleration ratio (the smoothest); when none does,
    the one with the lowest worst ratio.
    """
    T = float(duration)
    ta, tb = _GRID_IN * T, _GRID_OUT * T  # (c, 1)
    v0, v1 = np.asarray(v0, dtype=float), np.asarray(v1, dtype=float)
    d = np.asarray(q1, dtype=float) - np.asarray(q0, dtype=float)
    vc = (d - 0.5 * v0 * ta - 0.5 * v1 * tb) / (T - 0.5 * ta - 0.5 * tb)  # (c, 7)
    speed = np.maximum(np.maximum(np.abs(v0), np.abs(v1)), np.abs(vc)) / speed_max
    acc = 1.5 * np.maximum(np.abs(vc - v0) / ta, np.abs(v1 - vc) / tb) / acc_max
    worst = np.maximum(speed, acc)  # (c, 7)
    ok = worst <= 1.0
    i = np.where(
        ok.any(axis=0), np.argmin(np.where(ok, acc, np.inf), axis=0), np.argmin(worst, axis=0)
    )
    j = np.arange(d.size)
    return RampProfile(
        duration=T,
        ramp_in=ta[i, 0],
        ramp_out=tb[i, 0],
        cruise=vc[i, j],
        speed_ratio=speed[i, j],
        acc_ratio=acc[i, j],
    )


def _ramp_state(
    q0, v0, q1, v1, profile: RampProfile, t
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity and acceleration of every joint of `profile` at time `t` [s] (a float,
    or a column (m, 1) of times: then arrays (m, 7))."""
    T, ta, tb, vc = profile.duration, profile.ramp_in, profile.ramp_out, profile.cruise
    # First ramp: v = v0 + (vc - v0) h(s), h = 3 s^2 - 2 s^3, s = t / Ta; q integrates it.
    s = np.clip(t / np.maximum(ta, 1e-12), 0.0, 1.0)
    dv = vc - v0
    q = q0 + v0 * np.minimum(t, ta) + dv * ta * (s**3 - 0.5 * s**4)
    v = v0 + dv * (3 * s**2 - 2 * s**3)
    a = dv * 6 * s * (1 - s) / np.maximum(ta, 1e-12)
    cruise = t > ta
    q = np.where(cruise, q0 + 0.5 * (v0 + vc) * ta + vc * (t - ta), q)
    v, a = np.where(cruise, vc, v), np.where(cruise, 0.0, a)
    # Last ramp, counted back from the end: v = v1 - (v1 - vc) h(u), u = (T - t) / Tb.
    u = np.clip((T - t) / np.maximum(tb, 1e-12), 0.0, 1.0)
    dv = v1 - vc
    end = t >= T - tb
    q = np.where(end, q1 - v1 * (T - t) + dv * tb * (u**3 - 0.5 * u**4), q)
    v = np.where(end, v1 - dv * (3 * u**2 - 2 * u**3), v)
    a = np.where(end, dv * 6 * u * (1 - u) / np.maximum(tb, 1e-12), a)
    return q, v, a


def compute_ramp_pieces(q0, v0, q1, v1, profile: RampProfile) -> list[tuple[float, np.ndarray]]:
    """The quintic pieces of `profile` from (`q0`, `v0`) to (`q1`, `v1`), cut at every joint's
    ramp ends (each piece is exact: every joint is a quartic or less between two cuts)."""
    q0, v0, q1, v1 = (np.asarray(x, dtype=float) for x in (q0, v0, q1, v1))
    T = profile.duration
    cuts = np.concatenate([[0.0, T], profile.ramp_in, T - profile.ramp_out])
    cuts = np.unique(np.clip(cuts, 0.0, T))
    cuts = cuts[np.concatenate([[True], np.diff(cuts) > 1e-9])]
    cuts[-1] = T  # The last cut kept (within 1e-9 of T) is the end.
    q, v, a = _ramp_state(q0, v0, q1, v1, profile, cuts[:, None])  # (cuts, 7) each
    q[0], v[0], q[-1], v[-1] = q0, v0, q1, v1
    durations = (cuts[1:] - cuts[:-1]).tolist()
    coeffs = compute_quintic(q[:-1], v[:-1], a[:-1], q[1:], v[1:], a[1:], durations)
    return list(zip(durations, coeffs))


def compute_limit_violation(
    plan: JointPlan,
    kin: ArenaKinematics,
    *,
    lower: np.ndarray,
    upper: np.ndarray,
    speed_margin: float,
    torque_margin: float,
    dt: float,
) -> str:
    """Why `plan` breaks a limit ("" when it does not), checked every `dt` [s] and at `t_hit`.

    Joints within [`lower`, `upper`] [rad], speeds within `speed_margin` of the speed limits,
    inverse-dynamics torques (Pinocchio RNEA, with the kinematics' current gravity) within
    `torque_margin` of the torque limits.
    """
    times = np.arange(plan.t_start, plan.t_end + 1e-9, dt)
    if plan.t_hit is not None:
        times = np.sort(np.append(times, plan.t_hit))
    q, dq, ddq = plan.sample_many(times)
    low, high = q < lower - 1e-9, q > upper + 1e-9
    if low.any() or high.any():
        k, j = np.argwhere(low | high)[0]
        return f"joint limits: joint {j + 1} leaves them at t = {times[k] - plan.t_start:.2f} s"
    ratio = np.abs(dq) / kin.speed_limits
    k, j = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
    if ratio[k, j] > speed_margin + 1e-6:
        return f"speed: joint {j + 1} at {ratio[k, j]:.0%} of its limit"
    limit = kin.torque_limits * torque_margin
    taus = np.empty_like(q)
    for k, tau in enumerate(kin.compute_inverse_dynamics_rows(plan.robot, q, dq, ddq)):
        taus[k] = tau
    over = np.abs(taus) / limit
    bad = np.flatnonzero(over.max(axis=1) > 1.0)
    if bad.size:  # The first sample over a limit, and its joint most over it.
        k = int(bad[0])
        j = int(np.argmax(over[k]))
        return (
            f"torque: joint {j + 1} needs {abs(taus[k, j]):.1f} N m > {limit[j]:.1f} N m "
            f"at t = {times[k] - plan.t_start:.2f} s"
        )
    return ""
