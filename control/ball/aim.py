"""Where to send the ball: onto the net (a spike away from the opponents, or a feed to one of them)
or above the partner (a pass).

Net aim points are the ball centre at contact, searched on rings of candidate points inside the rim
and judged by the predicted net rebound (`control.ball.rebound`): a rebound that comes down on the set
again loses the point. Every function is pure given a seeded ``numpy.random.Generator``; the aim
noise is the only random part.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from control.ball.flight import FlightConfig
from control.ball.impact import ImpactModel
from control.ball.intercept import ArmTiming, HittingZone
from control.ball.mirror import compute_launch_velocity, compute_min_speed_time
from control.ball.rebound import Rebounds, compute_clearances, compute_feed_scores, compute_rebounds


@dataclass(frozen=True, kw_only=True)
class TargetConfig:
    """How aim points are searched (flight times and aim noise are the caller's)."""

    spike_margin: float = 0.06
    """Gap kept between a spike's contact point and the rim (beyond the ball radius) [m]."""
    spike_rings: int = 4
    """Rings of candidate net points for a spike (plus the centre)."""
    spike_sectors: int = 16
    """Candidate net points per ring for a spike."""
    feed_margin: float = 0.08
    """Gap kept between a feed's contact point and the rim (beyond the ball radius) [m]."""
    feed_rings: int = 5
    """Rings of candidate net points for a feed (plus the centre)."""
    feed_sectors: int = 24
    """Candidate net points per ring for a feed."""
    pass_height: float = 0.45
    """Height of the pass target above the ground [m]."""
    pass_radius: float = 0.55
    """Distance of the pass target from the partner's base axis [m]."""
    pass_lean: float = 1.0
    """Direction of the pass target from the partner's base: 0 toward the net, 1 toward the
    striker's contact point (a shorter, softer pass) [1]."""
    pass_arc: float = 1.0
    """With gravity, the pass flight time as a factor of the minimum-speed shot's [1]."""
    pass_slack: float = 0.1
    """Extra time the partner gets beyond its reach time [s]."""


# --- aim points on the net ------------------------------------------------------------------------
def _search_net(
    hit_pos, flight_time: float, flight: FlightConfig, *, margin: float, rings: int, sectors: int,
    score: Callable[[Rebounds], np.ndarray], net: ImpactModel,
) -> tuple[np.ndarray, float, float]:  # fmt: skip
    """The net point (the centre, then `rings` rings of `sectors` points inside
    ``surface_radius - r_ball - margin``) whose rebound's ``score`` (one per point, from
    `compute_rebounds`) is highest for a shot from `hit_pos` in `flight_time` [s] (the first of
    equal ones; the centre if none beats ``-inf``): ``(point, score, radius searched)``."""
    candidates, rebounds, r_max = _net_rebounds(
        hit_pos, flight_time, flight, margin=margin, rings=rings, sectors=sectors, net=net
    )
    return (*_best_point(candidates, score(rebounds)), r_max)


def _net_rebounds(
    hit_pos, flight_time: float, flight: FlightConfig, *, margin: float, rings: int, sectors: int,
    net: ImpactModel,
) -> tuple[np.ndarray, Rebounds, float]:  # fmt: skip
    """The candidate net points of `_search_net` (K, 3) [m], the rebounds of a shot from
    `hit_pos` in `flight_time` [s] landing on each, and the radius searched [m]."""
    r_max = flight.surface_radius - flight.ball_radius - margin
    z = flight.net_height + flight.ball_radius
    points = [(0.0, 0.0, z)]
    for i in range(1, rings + 1):
        rho = r_max * i / rings
        for j in range(sectors):
            a = 2 * math.pi * j / sectors
            points.append((rho * math.cos(a), rho * math.sin(a), z))
    candidates = np.array(points)
    v_land = compute_launch_velocity(hit_pos, candidates, flight_time, flight.g_vec)
    v_land += flight.g_vec * flight_time
    return candidates, compute_rebounds(candidates, v_land, net, flight), r_max


def _best_point(candidates: np.ndarray, scores: np.ndarray) -> tuple[np.ndarray, float]:
    """The candidate with the highest score (the first of equal ones; the first if none beats
    ``-inf``) and its score."""
    best, best_score = 0, -math.inf
    for k, s in enumerate(scores.tolist()):
        if s > best_score + 1e-9:
            best, best_score = k, s
    return candidates[best], best_score


def _add_aim_noise(point, rng: np.random.Generator, aim_noise: float, r_max: float) -> np.ndarray:
    """`point` moved by a horizontal normal aim error of `aim_noise` [m], kept within `r_max` [m]
    of the net's axis."""
    target = np.array(point, dtype=float)
    target[:2] += rng.normal(0.0, aim_noise, 2)
    rho = math.hypot(target[0], target[1])
    if rho > r_max:
        target[:2] *= r_max / rho
    return target


def compute_spike_target(
    hit_pos, *, opponents: Sequence[HittingZone], net: ImpactModel, flight: FlightConfig,
    rng: np.random.Generator, flight_time: float, aim_noise: float, cfg: TargetConfig | None = None,
) -> np.ndarray:  # fmt: skip
    """Aim point on the net of a spike struck at `hit_pos` with `flight_time` [s]: of the
    candidates whose rebound does not fall back onto the set, the one whose rebound stays
    farthest from the opponents' zones (`compute_rebound_clearance`), moved by a normal aim error
    of `aim_noise` [m] (kept ``spike_margin`` inside the rim)."""
    cfg = cfg or TargetConfig()

    def score(rebounds: Rebounds) -> np.ndarray:
        clearances = compute_clearances(rebounds, opponents)
        clearances[rebounds.falls_back] = -math.inf  # A rebound back onto the set loses the point.
        return clearances

    best, _, r_max = _search_net(
        hit_pos, flight_time, flight, margin=cfg.spike_margin, rings=cfg.spike_rings,
        sectors=cfg.spike_sectors, score=score, net=net,
    )  # fmt: skip
    return _add_aim_noise(best, rng, aim_noise, r_max)


def compute_feed_target(
    hit_pos, *, zone: HittingZone, flight_time: float, net: ImpactModel, flight: FlightConfig,
    rng: np.random.Generator, aim_noise: float, cfg: TargetConfig | None = None,
) -> tuple[np.ndarray, float]:  # fmt: skip
    """Aim point on the net whose predicted rebound goes through the middle of `zone`, for a shot
    from `hit_pos` with `flight_time` [s], moved by a normal aim error of `aim_noise` [m] (kept
    ``feed_margin`` inside the rim). Returns the point and its `compute_feed_score` before the
    aim error."""
    cfg = cfg or TargetConfig()
    best, best_score, r_max = _search_net(
        hit_pos, flight_time, flight, margin=cfg.feed_margin, rings=cfg.feed_rings,
        sectors=cfg.feed_sectors, score=lambda rebounds: compute_feed_scores(rebounds, zone),
        net=net,
    )  # fmt: skip
    return _add_aim_noise(best, rng, aim_noise, r_max), best_score


def compute_best_feed_target(
    hit_pos, *, zones: Sequence[HittingZone], flight_time: float, net: ImpactModel,
    flight: FlightConfig, rng: np.random.Generator, aim_noise: float,
    cfg: TargetConfig | None = None,
) -> np.ndarray:  # fmt: skip
    """`compute_feed_target` for each of `zones` (in order); the target that suits its zone best.

    The candidates' rebounds do not depend on the zone: they are computed once for all zones."""
    cfg = cfg or TargetConfig()
    if not zones:
        raise ValueError("`zones` must name at least one hitting zone")
    candidates, rebounds, r_max = _net_rebounds(
        hit_pos, flight_time, flight, margin=cfg.feed_margin, rings=cfg.feed_rings,
        sectors=cfg.feed_sectors, net=net,
    )  # fmt: skip
    best, best_score = None, -math.inf
    for zone in zones:  # The aim errors are drawn in the zones' order, one per zone.
        point, score = _best_point(candidates, compute_feed_scores(rebounds, zone))
        target = _add_aim_noise(point, rng, aim_noise, r_max)
        if best is None or score > best_score:
            best, best_score = target, score
    assert best is not None
    return best


# --- passes ---------------------------------------------------------------------------------------
def compute_pass_target(
    *, partner: HittingZone, flight: FlightConfig, rng: np.random.Generator, flight_time: float,
    aim_noise: float, partner_paddle=None, timing: ArmTiming | None = None, hit_pos=None,
    cfg: TargetConfig | None = None,
) -> tuple[np.ndarray, float]:  # fmt: skip
    """Aim point above the partner's hitting zone and a flight time that lets the partner get there.

    The point is ``pass_radius`` from the partner's base axis at ``pass_height``, toward the net,
    or, given the striker's contact point `hit_pos` [m], turned ``pass_lean`` of the way toward
    it (a shorter pass); it is moved by a normal aim error of `aim_noise` [m]. The flight time is
    the preferred `flight_time` [s] (with gravity and `hit_pos`: ``pass_arc`` times the
    minimum-speed shot's, ``sqrt(2 |dp| / g)``, a high soft arc), or longer: at least the reach
    time of the partner's paddle plus ``pass_slack``.
    """
    cfg = cfg or TargetConfig()
    timing = timing or ArmTiming()
    c = np.asarray(partner.center, dtype=float)
    direction = -c / (np.linalg.norm(c) or 1.0)
    if hit_pos is not None:
        to_hit = np.asarray(hit_pos, dtype=float)[:2] - c
        to_hit /= np.linalg.norm(to_hit) or 1.0
        direction = (1.0 - cfg.pass_lean) * direction + cfg.pass_lean * to_hit
        direction /= np.linalg.norm(direction) or 1.0
    target = np.array([*(c + cfg.pass_radius * direction), cfg.pass_height])
    target[:2] += rng.normal(0.0, aim_noise, 2)
    T = flight_time
    if hit_pos is not None and flight.gravity > 0:
        T = cfg.pass_arc * compute_min_speed_time(hit_pos, target, flight.gravity)
    if partner_paddle is not None:
        T = max(T, timing.compute_reach_time(partner_paddle, target) + cfg.pass_slack)
    return target, T
