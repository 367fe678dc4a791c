"""Time-parameterised paddle trajectories: approach to a strike, follow-through, return to ready.

Position follows quintic polynomials (position, velocity and acceleration continuous at every
phase boundary); orientation turns about one fixed axis, ``R(t) = R0 exp(s(t) r)`` with a quintic
rest-to-rest ``s`` from 0 to 1, so the angular velocity is ``R0 r s_dot`` along world axes.

Phases, with times from the start of the plan:

1. approach, ``[0, t_hit]``: from the current paddle state to the strike state;
2. follow-through, ``[t_hit, t_hit + follow_through]``: decelerate along the strike velocity
   to rest, holding the strike orientation;
3. return, ``[.., duration]``: rest to rest back to the ready pose.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from control.rotations import compute_exp, compute_log, compute_rotation_between


def compute_quintic(p0, v0, a0, p1, v1, a1, duration: float) -> np.ndarray:
    """Coefficients (6, d) of the quintic with the given boundary values over `duration` [s].

    ``p(t) = sum_k c[k] t^k``; each argument has shape (d,).
    """
    p0, v0, a0, p1, v1, a1 = (np.asarray(x, dtype=float) for x in (p0, v0, a0, p1, v1, a1))
    t = float(duration)
    if not t > 0:
        raise ValueError(f"`duration` must be > 0, got {duration!r}")
    c0, c1, c2 = p0, v0, a0 / 2.0
    # Solve for c3..c5 from p, v, a at t.
    mat = np.array(
        [[t**3, t**4, t**5], [3 * t**2, 4 * t**3, 5 * t**4], [6 * t, 12 * t**2, 20 * t**3]]
    )
    rhs = np.stack([p1 - (c0 + c1 * t + c2 * t**2), v1 - (c1 + 2 * c2 * t), a1 - 2 * c2])
    c345 = np.linalg.solve(mat, rhs)
    return np.vstack([c0, c1, c2, c345])


def compute_polynomial(
    coeffs: np.ndarray, t: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Value, first and second derivative of polynomial `coeffs` (6, d) at times `t` (n,)."""
    t = np.asarray(t, dtype=float)[:, None]
    powers = t ** np.arange(6)
    c = coeffs
    value = powers @ c
    d1 = powers[:, :5] @ (c[1:] * np.arange(1, 6)[:, None])
    d2 = powers[:, :4] @ (c[2:] * (np.arange(2, 6) * np.arange(1, 5))[:, None])
    return value, d1, d2


@dataclass(frozen=True, kw_only=True)
class PaddleState:
    """A paddle face pose and motion in the world frame."""

    pos: np.ndarray
    """Face centre, shape (3,) [m]."""
    rot: np.ndarray
    """Face orientation; its z column is the striking normal, shape (3, 3)."""
    vel: np.ndarray = field(default_factory=lambda: np.zeros(3))
    """Linear velocity, shape (3,) [m/s]."""
    acc: np.ndarray = field(default_factory=lambda: np.zeros(3))
    """Linear acceleration, shape (3,) [m/s^2]."""


@dataclass(frozen=True, kw_only=True)
class StrikeGoal:
    """Where the paddle must be, facing which way, moving how fast, and when."""

    pos: np.ndarray
    """Face centre at contact, world frame, shape (3,) [m]."""
    normal: np.ndarray
    """Striking normal at contact (unit), shape (3,)."""
    speed: float
    """Paddle speed along the normal at contact [m/s]."""
    t_hit: float
    """Time from now to contact [s]."""

    def __post_init__(self) -> None:
        pos = np.asarray(self.pos, dtype=float)
        normal = np.asarray(self.normal, dtype=float)
        if pos.shape != (3,) or not np.isfinite(pos).all():
            raise ValueError(f"strike `pos` must be 3 finite numbers, got {self.pos!r}")
        if normal.shape != (3,) or not np.isfinite(normal).all() or np.linalg.norm(normal) < 1e-6:
            raise ValueError(
                f"strike `normal` must be a finite non-zero 3-vector, got {self.normal!r}"
            )
        if not (np.isfinite(self.speed) and 0.0 <= self.speed <= 20.0):
            raise ValueError(f"strike `speed` must be in [0, 20] m/s, got {self.speed!r}")
        if not (np.isfinite(self.t_hit) and 0.05 <= self.t_hit <= 10.0):
            raise ValueError(f"strike `t_hit` must be in [0.05, 10] s, got {self.t_hit!r}")
        object.__setattr__(self, "pos", pos)
        object.__setattr__(self, "normal", normal / np.linalg.norm(normal))

    @property
    def vel(self) -> np.ndarray:
        """Paddle velocity at contact, shape (3,) [m/s]."""
        return self.speed * self.normal


@dataclass(frozen=True, kw_only=True)
class TrajectoryConfig:
    """Durations of the phases after contact."""

    follow_through: float = 0.25
    """Time to decelerate to rest after contact [s]."""
    return_time: float = 0.7
    """Time to go back to the ready pose after the follow-through [s]."""


@dataclass(frozen=True)
class _Segment:
    start: float
    duration: float
    pos: np.ndarray  # quintic coefficients (6, 3)
    rot0: np.ndarray  # (3, 3)
    rotvec: np.ndarray  # (3,) rotation over the segment, in rot0's frame
    s: np.ndarray  # quintic coefficients (6, 1) of the rotation parameter


class StrikeTrajectory:
    """Paddle reference over the three phases; sampled with `sample`."""

    def __init__(self, segments: list[_Segment], t_hit: float, strike: StrikeGoal) -> None:
        self._segments = segments
        self.t_hit = t_hit
        """Contact time from the start of the trajectory [s]."""
        self.strike = strike
        """The strike state this trajectory reaches at `t_hit`."""
        self.duration = segments[-1].start + segments[-1].duration
        """Total duration, ready pose reached [s]."""

    def sample(self, times) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Reference at `times` (n,) [s] (clamped to [0, duration]).

        Returns:
            pos (n, 3) [m], rot (n, 3, 3), vel (n, 6) linear and angular [m/s, rad/s],
            acc (n, 6) [m/s^2, rad/s^2].
        """
        t = np.clip(np.atleast_1d(np.asarray(times, dtype=float)), 0.0, self.duration)
        n = t.size
        pos, rot = np.zeros((n, 3)), np.zeros((n, 3, 3))
        vel, acc = np.zeros((n, 6)), np.zeros((n, 6))
        starts = np.array([seg.start for seg in self._segments])
        which = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(starts) - 1)
        for k, seg in enumerate(self._segments):
            mask = which == k
            if not mask.any():
                continue
            local = np.minimum(t[mask] - seg.start, seg.duration)
            p, v, a = compute_polynomial(seg.pos, local)
            s, sd, sdd = compute_polynomial(seg.s, local)
            axis_world = seg.rot0 @ seg.rotvec
            pos[mask], vel[mask, :3], acc[mask, :3] = p, v, a
            rot[mask] = seg.rot0 @ compute_exp(s * seg.rotvec)
            vel[mask, 3:] = sd * axis_world
            acc[mask, 3:] = sdd * axis_world
        return pos, rot, vel, acc


def _rotation_segment(
    rot0: np.ndarray, rot1: np.ndarray, duration: float
) -> tuple[np.ndarray, np.ndarray]:
    rotvec = compute_log(rot0.T @ rot1)
    s = compute_quintic([0.0], [0.0], [0.0], [1.0], [0.0], [0.0], duration)
    return rotvec, s


def build_strike_trajectory(
    start: PaddleState,
    strike: StrikeGoal,
    ready: PaddleState,
    cfg: TrajectoryConfig | None = None,
    *,
    roll: float = 0.0,
) -> StrikeTrajectory:
    """Approach `strike` from `start`, follow through, and return to `ready`.

    The strike orientation is the start orientation turned by the smallest rotation that takes
    its normal (z column) onto the strike normal, then by `roll` [rad] about that normal (the
    strike does not constrain the roll; planners try several).
    """
    cfg = cfg or TrajectoryConfig()
    zero = np.zeros(3)
    rot_hit = compute_rotation_between(start.rot[:, 2], strike.normal) @ start.rot
    rot_hit = compute_exp(strike.normal * float(roll)) @ rot_hit
    segments = []
    t_hit = strike.t_hit
    rotvec, s = _rotation_segment(start.rot, rot_hit, t_hit)
    coeffs = compute_quintic(start.pos, start.vel, start.acc, strike.pos, strike.vel, zero, t_hit)
    segments.append(_Segment(0.0, t_hit, coeffs, start.rot, rotvec, s))
    tf = cfg.follow_through
    stop = strike.pos + strike.vel * tf / 2.0
    coeffs = compute_quintic(strike.pos, strike.vel, zero, stop, zero, zero, tf)
    segments.append(_Segment(t_hit, tf, coeffs, rot_hit, zero, s * 0.0))
    tr = cfg.return_time
    rotvec, s = _rotation_segment(rot_hit, ready.rot, tr)
    coeffs = compute_quintic(stop, zero, zero, ready.pos, zero, zero, tr)
    segments.append(_Segment(t_hit + tf, tr, coeffs, rot_hit, rotvec, s))
    return StrikeTrajectory(segments, t_hit, strike)
