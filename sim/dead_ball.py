"""Dead balls without gravity: a ball no robot may reach any more, or out of the playing area.

Rule: "The rally ends and a point is awarded when: the ball contacts the ground or otherwise isn't
returned onto the net within 3 touches." With gravity a ball nobody plays comes down on the ground
within a second. Without gravity it would float on for ever, so the referee calls it at once: when
the ball's straight path (``p + v t``, exact without gravity until the next contact) never comes
back near the set and never within reach of a robot allowed to play it next before it reaches the
ground or leaves the playing area, the team to play it has not returned it.

Reach is judged from the shoulders (joint 2) with a radius larger than any arm can strike at, so a
ball a robot could still play is never called dead.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sim.config import ArenaConfig
from sim.referee_state import RefereeConfig


@dataclass(frozen=True, kw_only=True)
class PlayArea:
    """Where the ball can still be played: the referee's picture of the arena."""

    shoulders: np.ndarray
    """Centre of each robot's reach (its shoulder), shape (4, 3) [m]."""
    reach: float
    """Radius of a robot's reach around its shoulder, ball centre [m]."""
    set_radius: float
    """A ball centre within this horizontal distance of the net's axis ... [m]."""
    set_height: float
    """... and below this height may still touch the set (net, rim, legs) [m]."""
    radius: float
    """A ball centre farther than this from the net's axis has left the playing area [m]."""
    ball_radius: float
    """Ball radius: the ball reaches the ground when its centre is this low [m]."""
    horizon: float
    """Time ahead the straight path is followed [s]."""
    dt: float
    """Spacing of the points followed along it [s]."""

    def __post_init__(self) -> None:
        times = np.arange(0.0, self.horizon + 1e-9, self.dt)
        object.__setattr__(self, "_times", times[:, None])


def build_play_area(
    arena: ArenaConfig, rules: RefereeConfig, *, horizon: float = 10.0, dt: float = 0.02,
    margin: float = 0.05,
) -> PlayArea:  # fmt: skip
    """The `PlayArea` of `arena` under `rules` (`reach`, `shoulder_height` above the bases,
    `play_radius`): the set's outline grown by the rim, the ball and `margin` [m]; the path is
    followed `horizon` [s] ahead every `dt` [s]."""
    net, ball = arena.net, arena.ball
    shoulders = np.array([(x, y, rules.shoulder_height) for x, y in arena.bases], dtype=float)
    grow = net.rim_radius + ball.radius + margin
    return PlayArea(
        shoulders=shoulders, reach=rules.reach, set_radius=net.radius + grow,
        set_height=net.height + grow, radius=rules.play_radius, ball_radius=ball.radius,
        horizon=horizon, dt=dt,
    )  # fmt: skip


def compute_dead_ball(area: PlayArea, pos, vel, robots: Sequence[int]) -> str | None:
    """Why a ball at `pos` [m] moving at `vel` [m/s] without gravity is dead, or ``None``.

    ``"out_of_play"``: it is outside the playing area; ``"unreachable"``: its straight path, until
    it reaches the ground, leaves the playing area or the horizon ends, neither comes near the set
    nor within reach of any of `robots` (those allowed to play it next).
    """
    pos = np.asarray(pos, dtype=float)
    if np.hypot(pos[0], pos[1]) > area.radius:
        return "out_of_play"
    pts = pos + np.asarray(vel, dtype=float) * area._times  # type: ignore[attr-defined]
    rho = np.hypot(pts[:, 0], pts[:, 1])
    gone = (pts[:, 2] < area.ball_radius) | (rho > area.radius)
    if gone[0]:
        return None  # On the ground: the ground contact decides.
    if gone.any():
        end = int(np.argmax(gone))
        pts, rho = pts[:end], rho[:end]
    if np.any((rho < area.set_radius) & (pts[:, 2] < area.set_height)):
        return None
    for robot in robots:
        d = pts - area.shoulders[robot]
        if np.any(np.einsum("ij,ij->i", d, d) < area.reach**2):
            return None
    return "unreachable"
