"""Aim points on the net that feed the ball to a chosen opponent (a returnable shot)."""

from __future__ import annotations

import math

import numpy as np

from control.ball.flight import FlightConfig
from control.ball.impact import ImpactModel
from control.ball.intercept import HittingZone
from control.ball.strike import compute_launch_velocity

_REBOUND_TIMES = np.linspace(0.0, 1.5, 151)[:, None]


def compute_rebound(land_pos, land_vel, net: ImpactModel, flight: FlightConfig):
    """The net rebound of a ball landing at `land_pos` with `land_vel`, sampled every 10 ms for
    1.5 s, up to its first return to the net's height: ``(points (n, 3) [m], falls_back)`` where
    `falls_back` says it comes down on the set again (a fault: "the ball bounces and falls back
    onto the net or rim")."""
    v = net.compute_exit_velocity(np.asarray(land_vel, dtype=float), np.array([0.0, 0.0, 1.0]))
    pts = np.asarray(land_pos) + v * _REBOUND_TIMES + 0.5 * flight.g_vec * _REBOUND_TIMES**2
    above = pts[:, 2] > flight.net_height + flight.ball_radius
    above[0] = True  # The landing point itself.
    if above.all():
        return pts, False
    first_low = int(np.argmin(above))
    falls_back = math.hypot(*pts[first_low, :2]) < flight.net_radius + 2 * flight.ball_radius
    return pts[:first_low], falls_back


def compute_falls_back(land_pos, land_vel, net: ImpactModel, flight: FlightConfig) -> bool:
    """Whether the net rebound of a ball landing at `land_pos` with `land_vel` comes down on the
    set again."""
    return compute_rebound(land_pos, land_vel, net, flight)[1]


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


def compute_feed_target(
    hit_pos,
    *,
    zone: HittingZone,
    flight_time: float,
    net: ImpactModel,
    flight: FlightConfig,
    rng: np.random.Generator,
    aim_noise: float,
    margin: float = 0.08,
    rings: int = 5,
    sectors: int = 24,
) -> tuple[np.ndarray, float]:
    """Aim point on the net (ball centre at contact) whose predicted rebound goes through the
    middle of `zone`, for a shot from `hit_pos` with `flight_time` [s]; then perturbed by a normal
    aim error of `aim_noise` [m] (kept `margin` [m] inside the rim). Returns the point and its
    `compute_feed_score` before the perturbation."""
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
            score = compute_feed_score(p, v_land, zone, net, flight)
            if score > best_score + 1e-9:
                best, best_score = p, score
    target = best.copy()
    target[:2] += rng.normal(0.0, aim_noise, 2)
    rho = math.hypot(target[0], target[1])
    if rho > r_max:
        target[:2] *= r_max / rho
    return target, best_score


def compute_best_feed_target(
    hit_pos,
    *,
    zones,
    flight_time: float,
    net: ImpactModel,
    flight: FlightConfig,
    rng: np.random.Generator,
    aim_noise: float,
) -> np.ndarray:
    """`compute_feed_target` for each of `zones` (in order); the target that suits its zone best."""
    best = None
    for zone in zones:
        target, score = compute_feed_target(
            hit_pos, zone=zone, flight_time=flight_time, net=net, flight=flight, rng=rng,
            aim_noise=aim_noise,
        )  # fmt: skip
        if best is None or score > best[1]:
            best = (target, score)
    if best is None:
        raise ValueError("`zones` must name at least one hitting zone")
    return best[0]
