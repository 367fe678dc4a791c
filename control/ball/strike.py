"""Strike planning: the paddle's pose and velocity that send the ball on a predicted path to a target.

`compute_strike` solves the closed forms of `control.ball.mirror` (launch velocity, mirror law) for
a touch on the predicted path, accounting for the contact lasting `ImpactModel.duration` (the ball
leaves the face displaced, later); it schedules the touch at the sub-step phase the impact model was
identified at, rejects strikes through the rim, out of the zone, too fast for the paddle or too
early for the arm, and falls back to the best feasible (strike time, flight time) pair.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass

import numpy as np

from control.ball.flight import FlightConfig, compute_near_set
from control.ball.impact import ImpactModel
from control.ball.intercept import ArmTiming, HittingZone, compute_path_windows
from control.ball.mirror import (
    compute_face_wxyz,
    compute_launch_velocity,
    compute_min_speed_time,
    compute_mirror_law,
)
from control.ball.path import FlightPath
from control.linalg import cross3


@dataclass(frozen=True, kw_only=True)
class StrikeLimits:
    """Limits a strike must respect, and where the fallback search looks."""

    max_paddle_speed: float = 2.0
    """Largest paddle speed along its normal [m/s]."""
    rim_clearance: float = 0.01
    """Least gap between the outgoing ball and the rim (or net, ground) [m]."""
    zone_tolerance: float = 0.05
    """How far the paddle face may lie outside the hitting zone [m]."""
    time_factors: tuple[float, ...] = (1.0, 0.85, 1.2, 0.7, 1.45, 0.55, 1.8, 2.2)
    """Flight times tried, as factors of the requested one."""
    strike_spacing: float = 0.02
    """Spacing of the strike times tried along the in-zone windows [s]."""
    max_strike_times: int = 12
    """Most strike times tried."""
    phase: float = 0.5
    """Sub-step phase of the touch (as in `identify_impact_model`) the strike is scheduled at."""


@dataclass(frozen=True, kw_only=True, eq=False)
class StrikeState:
    """What the arm controller must realise: the paddle's pose and velocity at the touch."""

    robot: int
    """Striking robot."""
    t_hit: float
    """Time the ball touches the paddle face [s]."""
    face_pos: np.ndarray
    """Paddle face centre at `t_hit` (the ball centre is at ``face_pos + r n``), shape (3,) [m]."""
    normal: np.ndarray
    """Unit face normal, toward the ball, shape (3,)."""
    wxyz: np.ndarray
    """Paddle orientation (z axis along `normal`), shape (4,)."""
    paddle_speed: float
    """Paddle speed along `normal` [m/s]."""
    ball_pos: np.ndarray
    """Ball centre at `t_hit`, shape (3,) [m]."""
    ball_vel_in: np.ndarray
    """Ball velocity at `t_hit`, shape (3,) [m/s]."""
    ball_vel_out: np.ndarray
    """Planned ball velocity as it leaves the face, shape (3,) [m/s]."""
    t_exit: float
    """Time the ball leaves the face [s]."""
    exit_pos: np.ndarray
    """Ball centre as it leaves the face, shape (3,) [m]."""
    target: np.ndarray
    """Aim point of the ball centre, shape (3,) [m]."""
    flight_time: float
    """Planned flight time from `t_exit` to the target [s]."""

    @property
    def paddle_vel(self) -> np.ndarray:
        """Paddle velocity at the touch, ``paddle_speed * normal`` (no tangential part) [m/s]."""
        return self.paddle_speed * self.normal

    @property
    def t_arrive(self) -> float:
        """Planned time at the target [s]."""
        return self.t_exit + self.flight_time


@dataclass(frozen=True, kw_only=True)
class NoStrike:
    """An explicit "no strike", with the reason."""

    reason: str
    """Why no strike is possible."""


@dataclass(frozen=True, kw_only=True, eq=False)
class _Solution:
    """One candidate strike: the touch and the launch it makes (grid-parabola velocities)."""

    p_c: np.ndarray
    """Ball centre at the touch [m]."""
    v_in: np.ndarray
    """Slope of the incoming grid parabola at the touch [m/s]."""
    n: np.ndarray
    """Unit paddle normal, toward the ball."""
    s: float
    """Paddle speed along `n` [m/s]."""
    p_exit: np.ndarray
    """Ball centre as it leaves the face [m]."""
    u_out: np.ndarray
    """Slope of the outgoing grid parabola from `p_exit` to the target [m/s]."""


def _solve(path, t_c, target, T, paddle: ImpactModel, flight: FlightConfig) -> _Solution | None:
    """Strike at touch time `t_c` reaching `target` after flight time `T`; None if degenerate."""
    arc = path.arc_at(t_c)
    g = flight.g_vec
    half_dt_g = 0.5 * flight.timestep * g
    p_c = arc.position(t_c)
    v_in = arc.velocity(t_c) + half_dt_g  # Slope of the grid parabola.
    w = arc.angvel
    tau, r = paddle.duration, flight.ball_radius
    n, s, spin, g_contact = None, 0.0, None, np.zeros(3)
    u_out = compute_launch_velocity(p_c, target, T, g)
    for _ in range(6):
        # The impact must supply u_out less what gravity adds during the contact.
        n_new, s = compute_mirror_law(
            v_in, u_out - g_contact, paddle.restitution, paddle.tangential, spin, paddle.give
        )
        if n_new is None:
            return None
        n = n_new
        spin = (1.0 - paddle.tangential) * r * cross3(w, n)
        g_n = (g @ n) * n
        g_contact = tau * (paddle.gravity_normal * g_n + paddle.gravity_tangential * (g - g_n))
        v_t = v_in - (v_in @ n) * n
        p_exit = p_c + tau * (s * n + paddle.slide * v_t)
        u_out = compute_launch_velocity(p_exit, target, T, g)
    assert n is not None  # The loop ran.
    return _Solution(p_c=p_c, v_in=v_in, n=n, s=s, p_exit=p_exit, u_out=u_out)


def _outgoing_clear(
    p_exit, u_out, T, target_on_net: bool, flight: FlightConfig, clearance: float
) -> str | None:
    """Why the outgoing arc hits the set or ground before the target, or None if clear."""
    g = flight.g_vec
    s = np.arange(0.0, T, flight.timestep or 1e-3)
    pts = p_exit + u_out * s[:, None] + 0.5 * g * s[:, None] ** 2
    rho = np.hypot(pts[:, 0], pts[:, 1])
    rim = np.hypot(rho - flight.net_radius, pts[:, 2] - flight.net_height)
    if np.any(rim < flight.rim_radius + flight.ball_radius + clearance):
        return "passes through the rim"
    if target_on_net:
        # Only the last few steps may be near the net surface.
        early = s < T - 0.02
        if np.any(compute_near_set(flight, pts[early], margin=0.0)):
            return "touches the set before the target"
    elif np.any(compute_near_set(flight, pts, margin=clearance)):
        return "touches the set or ground"
    return None


def compute_strike(
    path: FlightPath,
    *,
    robot: int,
    zone: HittingZone,
    target,
    flight_time: float | None,
    now: float,
    paddle: ImpactModel,
    flight: FlightConfig,
    paddle_pos=None,
    limits: StrikeLimits | None = None,
    timing: ArmTiming | None = None,
    reference_wxyz=(1.0, 0.0, 0.0, 0.0),
    not_before: float | None = None,
) -> StrikeState | NoStrike:
    """Plan `robot`'s strike of the ball on `path` to `target` in `flight_time` (None: min speed).

    Tries strike times along the in-zone windows (earliest first, none before `not_before` [s],
    default `now`; the arm's reach time counts from `now` [s]) and flight times around the
    requested one, and returns the feasible strike nearest the request (flight-time ratio first,
    then lateness), or `NoStrike` with the most common reason. Never raises on bad input.
    """
    limits = limits or StrikeLimits()
    timing = timing or ArmTiming()
    target = np.asarray(target, dtype=float).reshape(-1)
    if target.shape != (3,) or not np.isfinite(target).all():
        return NoStrike(reason=f"target not three finite numbers: {target}")
    if not path.ok:
        return NoStrike(reason=f"no predicted path ({path.end}: {path.reason})")
    first = now if not_before is None else max(now, not_before)
    windows = [(max(lo, first), hi) for lo, hi in compute_path_windows(path, zone) if hi >= first]
    if not windows:
        return NoStrike(reason="the ball never enters the hitting zone")
    dt = flight.timestep or 1e-3
    start = paddle_pos if paddle_pos is not None else None
    times: list[float] = []
    for lo, hi in windows:
        t = lo
        while t <= hi and len(times) < limits.max_strike_times:
            # Schedule the touch `phase` of a step before a grid time.
            k = math.ceil(t / dt + limits.phase - 1e-9)
            t_c = (k - limits.phase) * dt
            # Times the arm cannot reach (judged at the ball's position) do not use up the budget.
            early = start is not None and t_c - now < timing.compute_reach_time(
                start, path.position(t_c)
            )
            if t_c <= hi and not early:
                times.append(t_c)
            t += limits.strike_spacing
    if not times:
        return NoStrike(reason="the arm cannot get there in time")
    if flight_time is None or not math.isfinite(flight_time) or flight_time <= 0:
        p0 = path.position(times[0])
        flight_time = compute_min_speed_time(p0, target, flight.gravity)
        if not math.isfinite(flight_time):
            flight_time = float(np.linalg.norm(target - p0)) / 4.0
    on_net = (
        math.hypot(target[0], target[1]) < flight.surface_radius
        and abs(target[2] - flight.net_height - flight.ball_radius) < 0.02
    )
    reasons: Counter[str] = Counter()
    best, best_cost = None, math.inf
    for factor in limits.time_factors:
        T = flight_time * factor
        for t_c in times:
            cost = abs(math.log(factor)) + 0.5 * (t_c - times[0])
            if cost >= best_cost:
                continue
            sol = _solve(path, t_c, target, T, paddle, flight)
            if sol is None:
                reasons["degenerate mirror law"] += 1
                continue
            n, s = sol.n, sol.s
            face = sol.p_c - flight.ball_radius * n
            why = None
            if (sol.v_in - s * n) @ n >= 0:
                why = "ball does not approach the face"
            elif abs(s) > limits.max_paddle_speed:
                why = f"paddle speed {abs(s):.2f} m/s over {limits.max_paddle_speed} m/s"
            elif not zone.contains(face, tol=limits.zone_tolerance):
                why = "paddle face outside the hitting zone"
            elif start is not None and t_c - now < timing.compute_reach_time(start, face):
                why = "the arm cannot get there in time"
            else:
                why = _outgoing_clear(
                    sol.p_exit, sol.u_out, T, on_net, flight, limits.rim_clearance
                )
            if why is not None:
                reasons[why] += 1
                continue
            best_cost = cost
            best = StrikeState(
                robot=robot,
                t_hit=t_c,
                face_pos=face,
                normal=n,
                wxyz=compute_face_wxyz(n, reference_wxyz),
                paddle_speed=float(s),
                ball_pos=sol.p_c,
                ball_vel_in=sol.v_in - 0.5 * flight.timestep * flight.g_vec,
                ball_vel_out=sol.u_out - 0.5 * flight.timestep * flight.g_vec,
                t_exit=t_c + paddle.duration,
                exit_pos=sol.p_exit,
                target=target,
                flight_time=T,
            )
    if best is None:
        reason = reasons.most_common(1)[0][0] if reasons else "no candidate strike"
        return NoStrike(reason=reason)
    return best
