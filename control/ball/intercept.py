"""Intercept: when the predicted ball is inside a robot's hitting zone, and which robot plays it.

A hitting zone is an annulus around the base axis (``r_min <= |p_xy - c| <= r_max``) between two
heights. On one ballistic arc the horizontal motion is linear, so the times inside each circle solve
``|p_xy + u_xy t - c|^2 = r^2`` in closed form (a quadratic in t; a vertical ball is inside for all
or no t; a tangent touches at one instant), and the height window is a quadratic too.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from control.ball.path import Arc, FlightPath

Interval = tuple[float, float]


@dataclass(frozen=True, kw_only=True)
class HittingZone:
    """The region where a robot can strike the ball (ball centre), around its base axis."""

    center: tuple[float, float]
    """Base position (x, y) [m]."""
    r_min: float = 0.3
    """Inner radius from the base axis [m]."""
    r_max: float = 0.75
    """Outer radius from the base axis [m]."""
    z_min: float = 0.2
    """Lowest strike height [m]."""
    z_max: float = 0.9
    """Highest strike height [m]."""

    def contains(self, p, tol: float = 1e-9) -> bool:
        """Whether point `p` is inside the zone (within `tol` [m])."""
        rho = math.hypot(p[0] - self.center[0], p[1] - self.center[1])
        return (
            self.r_min - tol <= rho <= self.r_max + tol
            and self.z_min - tol <= p[2] <= self.z_max + tol
        )


@dataclass(frozen=True, kw_only=True)
class ArmTiming:
    """How long an arm needs to bring its paddle somewhere."""

    latency: float = 0.1
    """Time to start moving and to settle into the strike [s]."""
    speed: float = 1.0
    """Average paddle speed on the way [m/s]."""

    def compute_reach_time(self, start, goal) -> float:
        """Time to move the paddle from `start` to `goal` [s]."""
        return self.latency + float(np.linalg.norm(np.subtract(goal, start))) / self.speed


def build_hitting_zones(bases: Sequence[tuple[float, float]], **fields) -> tuple[HittingZone, ...]:
    """One `HittingZone` per base, sharing the other fields."""
    return tuple(HittingZone(center=(float(x), float(y)), **fields) for x, y in bases)


def _intersect(a: list[Interval], b: list[Interval]) -> list[Interval]:
    out = []
    for lo1, hi1 in a:
        for lo2, hi2 in b:
            lo, hi = max(lo1, lo2), min(hi1, hi2)
            if lo <= hi:
                out.append((lo, hi))
    return sorted(out)


def _quadratic_below(a: float, b: float, c: float, lo: float, hi: float) -> list[Interval]:
    """Sub-intervals of [lo, hi] where ``a s^2 + b s + c <= 0``."""
    if abs(a) < 1e-14:
        if abs(b) < 1e-14:
            return [(lo, hi)] if c <= 0 else []
        root = -c / b
        return (
            [(lo, min(hi, root))]
            if b > 0 and root >= lo
            else [(max(lo, root), hi)]
            if b < 0 and root <= hi
            else []
        )
    disc = b * b - 4 * a * c
    if disc < 0:
        return [(lo, hi)] if a < 0 else []
    sq = math.sqrt(disc)
    r1, r2 = sorted(((-b - sq) / (2 * a), (-b + sq) / (2 * a)))
    if a > 0:
        return [(max(lo, r1), min(hi, r2))] if max(lo, r1) <= min(hi, r2) else []
    out = []
    if lo <= r1:
        out.append((lo, min(hi, r1)))
    if r2 <= hi:
        out.append((max(lo, r2), hi))
    return out


def compute_zone_windows(arc: Arc, zone: HittingZone) -> list[Interval]:
    """Time intervals of `arc` with the ball centre inside `zone`, sorted [s].

    Horizontally ``d(s) = p_xy - c + u_xy s``; inside the outer circle where
    ``|u_xy|^2 s^2 + 2 u_xy.d0 s + |d0|^2 - r_max^2 <= 0``, outside the inner one where the same
    form with `r_min` is >= 0; the height ``z(s) = z0 + u_z s - g s^2/2`` within the window.
    """
    lo, hi = 0.0, arc.t1 - arc.t0
    d0 = arc.pos[:2] - np.asarray(zone.center)
    u = arc.u
    a, b, c = float(u[:2] @ u[:2]), 2.0 * float(u[:2] @ d0), float(d0 @ d0)
    outer = _quadratic_below(a, b, c - zone.r_max**2, lo, hi)
    inner_out = _quadratic_below(-a, -b, zone.r_min**2 - c, lo, hi)
    g = -float(arc.g[2])
    z_low = _quadratic_below(0.5 * g, -u[2], zone.z_min - arc.pos[2], lo, hi)  # z >= z_min.
    z_high = _quadratic_below(-0.5 * g, u[2], arc.pos[2] - zone.z_max, lo, hi)  # z <= z_max.
    windows = _intersect(_intersect(_intersect(outer, inner_out), z_low), z_high)
    return [(arc.t0 + s0, arc.t0 + s1) for s0, s1 in windows]


def compute_path_windows(path: FlightPath, zone: HittingZone) -> list[Interval]:
    """Time intervals of the whole `path` with the ball inside `zone` [s]."""
    return [w for arc in path.arcs for w in compute_zone_windows(arc, zone)]


@dataclass(frozen=True, kw_only=True)
class Intercept:
    """The robot that plays the ball, and when."""

    robot: int
    """Index of the robot."""
    time: float
    """Earliest feasible strike time [s]."""
    window: Interval
    """The in-zone interval containing `time` [s]."""
    pos: np.ndarray
    """Predicted ball centre at `time`, shape (3,) [m]."""


def compute_intercept(
    path: FlightPath,
    zones: Sequence[HittingZone],
    *,
    now: float,
    eligible: Sequence[int] | None = None,
    paddles: Sequence | None = None,
    timing: ArmTiming | None = None,
) -> Intercept | None:
    """The earliest feasible intercept over the `eligible` robots, or ``None`` (a miss).

    A time t in a robot's window is feasible when ``t - now`` is at least that arm's reach time from
    its current paddle position (``paddles[i]``; the zone's middle when ``None``) to the ball.
    """
    if not path.ok:
        return None
    timing = timing or ArmTiming()
    robots = range(len(zones)) if eligible is None else eligible
    best: Intercept | None = None
    for i in robots:
        zone = zones[i]
        for lo, hi in compute_path_windows(path, zone):
            lo = max(lo, now)
            if lo > hi:
                continue
            start = paddles[i] if paddles is not None else _zone_middle(zone, path.position(lo))
            # The reach time depends on where the ball is; a few fixed-point passes settle it.
            t = lo
            for _ in range(4):
                t = max(lo, now + timing.compute_reach_time(start, path.position(t)))
            if t <= hi and (best is None or t < best.time):
                best = Intercept(robot=i, time=t, window=(lo, hi), pos=path.position(t))
            if t <= hi:
                break
    return best


def _zone_middle(zone: HittingZone, toward) -> np.ndarray:
    c = np.asarray(zone.center)
    d = np.asarray(toward[:2]) - c
    d = d / (np.linalg.norm(d) or 1.0)
    rho = 0.5 * (zone.r_min + zone.r_max)
    return np.array([*(c + rho * d), 0.5 * (zone.z_min + zone.z_max)])
