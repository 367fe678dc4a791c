"""The net rebound of a ball landing on the set, for many landings at once.

A landing at ``p`` with velocity ``v`` leaves the net with `ImpactModel.compute_exit_velocity`
(face normal up) and flies ballistically; it is sampled every 10 ms for 1.5 s up to its first
return to the net's height. A rebound that comes down on the set there "falls back onto the net or
rim" (a fault). Aim searches judge every candidate point of the net at once (`Rebounds`, one row
per landing); the one-landing functions are the same computation with one row.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from control.ball.flight import FlightConfig
from control.ball.impact import ImpactModel
from control.ball.intercept import HittingZone

REBOUND_TIMES = np.linspace(0.0, 1.5, 151)[:, None]
"""Sample times of a net rebound, every 10 ms for 1.5 s [s]."""
_UP = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True, kw_only=True)
class Rebounds:
    """The sampled net rebounds of K landings."""

    points: np.ndarray
    """Ball centres at `REBOUND_TIMES`, shape (K, 151, 3) [m]."""
    kept: np.ndarray
    """Samples up to the first return to the net's height, shape (K,) (151: never returns)."""
    falls_back: np.ndarray
    """Whether each rebound comes down on the set again, shape (K,) of bool."""

    def cut(self, k: int) -> np.ndarray:
        """Landing `k`'s samples up to its first return to the net's height, shape (n, 3) [m]."""
        return self.points[k, : self.kept[k]]


@functools.lru_cache(maxsize=4)
def _compute_drop(gx: float, gy: float, gz: float) -> np.ndarray:
    """``g t^2 / 2`` at `REBOUND_TIMES` for gravity ``(gx, gy, gz)`` [m/s^2], shape (151, 3) [m]
    (read-only: shared by every call)."""
    drop = 0.5 * np.array([gx, gy, gz]) * REBOUND_TIMES**2
    drop.flags.writeable = False
    return drop


def compute_rebounds(land_pos, land_vel, net: ImpactModel, flight: FlightConfig) -> Rebounds:
    """The rebounds of landings at `land_pos` with `land_vel`, each shape (K, 3) [m], [m/s]."""
    pos, vel = np.asarray(land_pos, dtype=float), np.asarray(land_vel, dtype=float)
    out = net.compute_exit_velocity(vel, _UP)
    t = REBOUND_TIMES
    pts: np.ndarray = pos[:, None, :] + out[:, None, :] * t + _compute_drop(*flight.g_vec.tolist())
    above = pts[:, :, 2] > flight.net_height + flight.ball_radius
    above[:, 0] = True  # The landing point itself.
    never = np.asarray(above.all(axis=1))
    kept = np.where(never, above.shape[1], np.argmin(above, axis=1))
    rim = flight.net_radius + 2 * flight.ball_radius
    # Where each rebound returns to the net's height (a rebound that never does: any sample).
    low = pts[np.arange(len(pts)), np.minimum(kept, above.shape[1] - 1), :2].tolist()
    falls_back = np.array([
        not low_never and math.hypot(x, y) < rim
        for (x, y), low_never in zip(low, never.tolist(), strict=True)
    ], dtype=bool)  # fmt: skip
    return Rebounds(points=pts, kept=kept, falls_back=falls_back)


def compute_feed_scores(rebounds: Rebounds, zone: HittingZone) -> np.ndarray:
    """How well each rebound suits `zone`, shape (K,) (>= 0 is good, larger is better): one minus
    the least normalised distance between the rebound (up to its return to the net's height) and
    the middle of the zone (mid radius, mid height); ``-inf`` when it falls back onto the set."""
    pts = rebounds.points
    rho = np.hypot(pts[:, :, 0] - zone.center[0], pts[:, :, 1] - zone.center[1])
    rho_mid = 0.5 * (zone.r_min + zone.r_max)
    z_mid = 0.5 * (zone.z_min + zone.z_max)
    half_width = 0.5 * (zone.r_max - zone.r_min)
    half_height = 0.5 * (zone.z_max - zone.z_min)
    miss = np.hypot((rho - rho_mid) / half_width, (pts[:, :, 2] - z_mid) / half_height)
    miss[np.arange(miss.shape[1]) >= rebounds.kept[:, None]] = math.inf
    scores = 1.0 - miss.min(axis=1)
    scores[rebounds.falls_back] = -math.inf
    return scores


def compute_clearances(rebounds: Rebounds, opponents: Sequence[HittingZone]) -> np.ndarray:
    """How far each rebound (all 1.5 s of it, above the ground) stays from the opponents' zones,
    shape (K,) [m] (larger is better): the smallest horizontal distance outside any opponent's
    outer circle while the ball is within that opponent's height window (0 or less: the rebound
    enters the zone; 10 if never in one)."""
    pts = rebounds.points
    z = pts[:, :, 2]
    best = np.full(len(pts), math.inf)
    for zone in opponents:
        inside = (z > 0.0) & (z >= zone.z_min) & (z <= zone.z_max)
        rho = np.hypot(pts[:, :, 0] - zone.center[0], pts[:, :, 1] - zone.center[1])
        gap = np.where(inside, rho - zone.r_max, math.inf).min(axis=1)
        np.minimum(best, gap, out=best)
    best[~np.isfinite(best)] = 10.0
    return best


# --- one landing ----------------------------------------------------------------------------------
def compute_rebound(land_pos, land_vel, net: ImpactModel, flight: FlightConfig):
    """The net rebound of a ball landing at `land_pos` with `land_vel`, sampled every 10 ms for
    1.5 s, up to its first return to the net's height: ``(points (n, 3) [m], falls_back)``."""
    rebounds = compute_rebounds([land_pos], [land_vel], net, flight)
    return rebounds.cut(0), bool(rebounds.falls_back[0])


def compute_falls_back(land_pos, land_vel, net: ImpactModel, flight: FlightConfig) -> bool:
    """Whether the net rebound of a ball landing at `land_pos` with `land_vel` comes down on the
    set again."""
    return bool(compute_rebounds([land_pos], [land_vel], net, flight).falls_back[0])


def compute_rebound_clearance(
    land_pos, land_vel, opponents: Sequence[HittingZone], net: ImpactModel, flight: FlightConfig
) -> float:
    """`compute_clearances` of one landing at `land_pos` with `land_vel` [m]."""
    return float(compute_clearances(compute_rebounds([land_pos], [land_vel], net, flight),
                                    opponents)[0])  # fmt: skip


def compute_feed_score(
    land_pos, land_vel, zone: HittingZone, net: ImpactModel, flight: FlightConfig
) -> float:
    """`compute_feed_scores` of one landing at `land_pos` with `land_vel`."""
    return float(compute_feed_scores(compute_rebounds([land_pos], [land_vel], net, flight),
                                     zone)[0])  # fmt: skip
