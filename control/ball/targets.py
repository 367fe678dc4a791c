"""Where to send the ball: a spike onto the net away from the opponents, or a pass to the partner.

Both are pure functions of the state, their config and a seeded ``numpy.random.Generator`` (the
aim noise is the only random part).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from control.ball.aim import compute_falls_back
from control.ball.flight import FlightConfig
from control.ball.impact import ImpactModel
from control.ball.intercept import ArmTiming, HittingZone
from control.ball.strike import compute_launch_velocity


@dataclass(frozen=True, kw_only=True)
class TargetConfig:
    """How spikes and passes are aimed."""

    spike_margin: float = 0.06
    """Gap kept between the spike's contact point and the rim (beyond the ball radius) [m]."""
    spike_time: float = 0.3
    """Flight time of a spike [s]."""
    spike_rings: int = 4
    """Rings of candidate net points (plus the centre)."""
    spike_sectors: int = 16
    """Candidate net points per ring."""
    pass_height: float = 0.6
    """Height of the pass target above the ground [m]."""
    pass_radius: float = 0.5
    """Distance of the pass target from the partner's base axis, toward the net [m]."""
    pass_time: float = 0.6
    """Preferred pass flight time [s] (longer if the partner needs it)."""
    pass_slack: float = 0.1
    """Extra time the partner gets beyond its reach time [s]."""
    aim_noise: float = 0.005
    """Standard deviation of the horizontal aim error [m]."""


def compute_rebound_clearance(
    land_pos, land_vel, opponents: Sequence[HittingZone], net: ImpactModel, flight: FlightConfig
) -> float:
    """How far the predicted net rebound stays from the opponents' zones [m] (larger is better).

    The rebound ``net.compute_exit_velocity`` is flown ballistically for up to 1.5 s; the clearance
    is the smallest horizontal distance outside any opponent's outer circle while the ball is within
    that opponent's height window (0 or less: the rebound enters the zone).
    """
    v = net.compute_exit_velocity(np.asarray(land_vel, dtype=float), np.array([0.0, 0.0, 1.0]))
    s = np.linspace(0.0, 1.5, 151)[:, None]
    pts = np.asarray(land_pos) + v * s + 0.5 * flight.g_vec * s * s
    pts = pts[pts[:, 2] > 0.0]
    best = math.inf
    for zone in opponents:
        inside = (pts[:, 2] >= zone.z_min) & (pts[:, 2] <= zone.z_max)
        if inside.any():
            d = (
                np.hypot(pts[inside, 0] - zone.center[0], pts[inside, 1] - zone.center[1])
                - zone.r_max
            )
            best = min(best, float(d.min()))
    return best if math.isfinite(best) else 10.0


def compute_spike_target(
    hit_pos,
    *,
    opponents: Sequence[HittingZone],
    net: ImpactModel,
    flight: FlightConfig,
    rng: np.random.Generator,
    cfg: TargetConfig | None = None,
) -> tuple[np.ndarray, float]:
    """Aim point on the net (ball centre at contact) and flight time of a spike struck at `hit_pos`.

    Candidates on rings inside ``surface_radius - r_ball - spike_margin``; the one whose predicted
    rebound stays farthest from both opponents' zones wins, then the aim noise moves it (kept
    inside the same radius).
    """
    cfg = cfg or TargetConfig()
    r_max = flight.surface_radius - flight.ball_radius - cfg.spike_margin
    z = flight.net_height + flight.ball_radius
    candidates = [(0.0, 0.0)]
    for i in range(1, cfg.spike_rings + 1):
        rho = r_max * i / cfg.spike_rings
        for j in range(cfg.spike_sectors):
            a = 2 * math.pi * j / cfg.spike_sectors
            candidates.append((rho * math.cos(a), rho * math.sin(a)))
    T = cfg.spike_time
    best, best_score = None, -math.inf
    for x, y in candidates:
        p = np.array([x, y, z])
        v_land = compute_launch_velocity(hit_pos, p, T, flight.g_vec) + flight.g_vec * T
        if compute_falls_back(p, v_land, net, flight):
            continue  # A rebound back onto the set loses the point.
        score = compute_rebound_clearance(p, v_land, opponents, net, flight)
        if score > best_score + 1e-9:
            best, best_score = p, score
    target = (best if best is not None else np.array([0.0, 0.0, z])).copy()
    target[:2] += rng.normal(0.0, cfg.aim_noise, 2)
    rho = math.hypot(target[0], target[1])
    if rho > r_max:
        target[:2] *= r_max / rho
    return target, T


def compute_pass_target(
    *,
    partner: HittingZone,
    flight: FlightConfig,
    rng: np.random.Generator,
    partner_paddle=None,
    timing: ArmTiming | None = None,
    cfg: TargetConfig | None = None,
) -> tuple[np.ndarray, float]:
    """Aim point above the partner's hitting zone and a flight time that lets the partner get there.

    The point is `pass_radius` from the partner's base axis toward the net, at `pass_height`; the
    flight time is ``max(pass_time, reach time of the partner's paddle + pass_slack)``.
    """
    cfg = cfg or TargetConfig()
    timing = timing or ArmTiming()
    c = np.asarray(partner.center, dtype=float)
    toward_net = -c / (np.linalg.norm(c) or 1.0)
    target = np.array([*(c + cfg.pass_radius * toward_net), cfg.pass_height])
    target[:2] += rng.normal(0.0, cfg.aim_noise, 2)
    T = cfg.pass_time
    if partner_paddle is not None:
        T = max(T, timing.compute_reach_time(partner_paddle, target) + cfg.pass_slack)
    return target, T
