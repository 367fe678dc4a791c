"""Where to send the ball: onto the net (a spike away from the opponents, or a feed to one of them)
or above the partner (a pass).

Net aim points are the ball centre at contact, searched on rings of candidate points inside the rim
and judged by the predicted net rebound (`compute_rebound`): a rebound that comes down on the set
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

_REBOUND_TIMES = np.linspace(0.0, 1.5, 151)[:, None]
"""Sample times of a net rebound, every 10 ms for 1.5 s [s]."""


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


# --- the net rebound ------------------------------------------------------------------------------
def _fly_rebound(land_pos, land_vel, net: ImpactModel, flight: FlightConfig) -> np.ndarray:
    """Ball centres of the net rebound at `_REBOUND_TIMES`, shape (151, 3) [m]."""
    v = net.compute_exit_velocity(np.asarray(land_vel, dtype=float), np.array([0.0, 0.0, 1.0]))
    return np.asarray(land_pos) + v * _REBOUND_TIMES + 0.5 * flight.g_vec * _REBOUND_TIMES**2


def _cut_rebound(pts: np.ndarray, flight: FlightConfig) -> tuple[np.ndarray, bool]:
    """`pts` up to the rebound's first return to the net's height, and whether it falls back."""
    above = pts[:, 2] > flight.net_height + flight.ball_radius
    above[0] = True  # The landing point itself.
    if above.all():
        return pts, False
    first_low = int(np.argmin(above))
    falls_back = math.hypot(*pts[first_low, :2]) < flight.net_radius + 2 * flight.ball_radius
    return pts[:first_low], falls_back


def compute_rebound(land_pos, land_vel, net: ImpactModel, flight: FlightConfig):
    """The net rebound of a ball landing at `land_pos` with `land_vel`, sampled every 10 ms for
    1.5 s, up to its first return to the net's height: ``(points (n, 3) [m], falls_back)`` where
    `falls_back` says it comes down on the set again (a fault: "the ball bounces and falls back
    onto the net or rim")."""
    return _cut_rebound(_fly_rebound(land_pos, land_vel, net, flight), flight)


def compute_falls_back(land_pos, land_vel, net: ImpactModel, flight: FlightConfig) -> bool:
    """Whether the net rebound of a ball landing at `land_pos` with `land_vel` comes down on the
    set again."""
    return compute_rebound(land_pos, land_vel, net, flight)[1]


def _clearance(pts: np.ndarray, opponents: Sequence[HittingZone]) -> float:
    pts = pts[pts[:, 2] > 0.0]
    best = math.inf
    for zone in opponents:
        inside = (pts[:, 2] >= zone.z_min) & (pts[:, 2] <= zone.z_max)
        if inside.any():
            rho = np.hypot(pts[inside, 0] - zone.center[0], pts[inside, 1] - zone.center[1])
            best = min(best, float((rho - zone.r_max).min()))
    return best if math.isfinite(best) else 10.0


def compute_rebound_clearance(
    land_pos, land_vel, opponents: Sequence[HittingZone], net: ImpactModel, flight: FlightConfig
) -> float:
    """How far the net rebound (over 1.5 s) stays from the opponents' zones [m] (larger is better):
    the smallest horizontal distance outside any opponent's outer circle while the ball is within
    that opponent's height window (0 or less: the rebound enters the zone; 10 if never in one)."""
    return _clearance(_fly_rebound(land_pos, land_vel, net, flight), opponents)


def compute_feed_score(
    land_pos, land_vel, zone: HittingZone, net: ImpactModel, flight: FlightConfig
) -> float:
    """How well the net rebound of a ball landing at `land_pos` with `land_vel` suits `zone` (>= 0
    is good, larger is better): one minus the least normalised distance between the rebound and
    the middle of the zone (mid radius, mid height) over its first 1.5 s; ``-inf`` when the
    rebound falls back onto the set."""
    pts, falls_back = compute_rebound(land_pos, land_vel, net, flight)
    if falls_back or not len(pts):
        return -math.inf
    rho = np.hypot(pts[:, 0] - zone.center[0], pts[:, 1] - zone.center[1])
    rho_mid = 0.5 * (zone.r_min + zone.r_max)
    z_mid = 0.5 * (zone.z_min + zone.z_max)
    half_width = 0.5 * (zone.r_max - zone.r_min)
    half_height = 0.5 * (zone.z_max - zone.z_min)
    miss = np.hypot((rho - rho_mid) / half_width, (pts[:, 2] - z_mid) / half_height)
    return float(1.0 - miss.min())


# --- aim points on the net ------------------------------------------------------------------------
def _search_net(
    hit_pos, flight_time: float, flight: FlightConfig, *, margin: float, rings: int, sectors: int,
    score: Callable[[np.ndarray, np.ndarray], float],
) -> tuple[np.ndarray, float, float]:  # fmt: skip
    """The net point (the centre, then `rings` rings of `sectors` points inside
    ``surface_radius - r_ball - margin``) whose ``score(point, landing velocity)`` is highest for
    a shot from `hit_pos` in `flight_time` [s] (the centre if none beats ``-inf``): ``(point,
    score, radius searched)``."""
    r_max = flight.surface_radius - flight.ball_radius - margin
    z = flight.net_height + flight.ball_radius
    best, best_score = np.array([0.0, 0.0, z]), -math.inf
    for i in range(rings + 1):
        rho = r_max * i / rings
        for j in range(sectors if i else 1):
            a = 2 * math.pi * j / sectors
            p = np.array([rho * math.cos(a), rho * math.sin(a), z])
            v_land = (
                compute_launch_velocity(hit_pos, p, flight_time, flight.g_vec)
                + flight.g_vec * flight_time
            )
            s = score(p, v_land)
            if s > best_score + 1e-9:
                best, best_score = p, s
    return best, best_score, r_max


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

    def score(p, v_land) -> float:
        pts = _fly_rebound(p, v_land, net, flight)
        if _cut_rebound(pts, flight)[1]:
            return -math.inf  # A rebound back onto the set loses the point.
        return _clearance(pts, opponents)

    best, _, r_max = _search_net(
        hit_pos, flight_time, flight, margin=cfg.spike_margin, rings=cfg.spike_rings,
        sectors=cfg.spike_sectors, score=score,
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
        sectors=cfg.feed_sectors, score=lambda p, v: compute_feed_score(p, v, zone, net, flight),
    )  # fmt: skip
    return _add_aim_noise(best, rng, aim_noise, r_max), best_score


def compute_best_feed_target(
    hit_pos, *, zones: Sequence[HittingZone], flight_time: float, net: ImpactModel,
    flight: FlightConfig, rng: np.random.Generator, aim_noise: float,
    cfg: TargetConfig | None = None,
) -> np.ndarray:  # fmt: skip
    """`compute_feed_target` for each of `zones` (in order); the target that suits its zone best."""
    best = None
    for zone in zones:
        target, score = compute_feed_target(
            hit_pos, zone=zone, flight_time=flight_time, net=net, flight=flight, rng=rng,
            aim_noise=aim_noise, cfg=cfg,
        )  # fmt: skip
        if best is None or score > best[1]:
            best = (target, score)
    if best is None:
        raise ValueError("`zones` must name at least one hitting zone")
    return best[0]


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
