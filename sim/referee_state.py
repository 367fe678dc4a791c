"""The referee's records: the game phase, the rule parameters and the immutable referee state.

The rules that move from one state to the next are in `sim.referee`.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from sim.config import check_positive, check_range
from sim.constants import NUM_ROBOTS, ROBOT_TEAM, Team


class Phase(enum.Enum):
    """Where the game is."""

    DEAD_BALL = "dead_ball"
    """Between points or serve attempts: contacts are ignored until `begin_serve`."""
    SERVE_TOSS = "serve_toss"
    """The ball is tossed; the server must hit it."""
    SERVE_FLIGHT = "serve_flight"
    """The server hit it; it must land on the net, clear of the rim."""
    RALLY = "rally"
    """The ball is in play."""
    GAME_OVER = "game_over"
    """A team has won."""


@dataclass(frozen=True, kw_only=True)
class RefereeConfig:
    """Rule parameters."""

    points_to_win: int = 21
    """Points that win a game."""
    win_by: int = 2
    """Required lead at the end of a game."""
    max_touches: int = 3
    """Touches allowed per possession."""
    serve_order: tuple[int, ...] = (0, 1, 3, 2)
    """Serving sequence, alternating the teams' robots."""
    pocket_radius: float = 0.385
    """A serve landing with the ball's centre farther than this from the net's axis is a pocket [m]."""
    pocket_window: float = 0.03
    """A rim contact this soon after a net contact is part of the same (pocket) bounce [s]."""
    touch_window: float = 0.05
    """Contacts of one robot this close together are one touch [s]."""
    roll_time: float = 0.08
    """A single net contact longer than this is a roll [s] (a bounce lasts ~15 ms)."""
    possession_timeout: float = 6.0
    """A possession longer than this without reaching the net is lost [s]."""
    reach: float = 1.1
    """Without gravity, a ball whose path stays farther than this from the shoulder of every
    robot allowed to play it (and away from the set) is dead at once [m] (`sim.dead_ball`;
    more than any arm strikes at)."""
    shoulder_height: float = 0.333
    """Height of an arm's shoulder (joint 2), the centre of its reach [m]."""
    play_radius: float = 3.0
    """Without gravity, a ball farther than this from the net's axis is out of play [m]."""

    def __post_init__(self) -> None:
        check_range("points_to_win", self.points_to_win, 1, 1000)
        check_range("win_by", self.win_by, 1, 100)
        check_range("max_touches", self.max_touches, 1, 10)
        if sorted(self.serve_order) != list(range(NUM_ROBOTS)) or any(
            ROBOT_TEAM[a] is ROBOT_TEAM[b] for a, b in zip(self.serve_order, self.serve_order[1:])
        ):
            raise ValueError(
                f"`serve_order` must list robots 0-3 alternating teams, got {self.serve_order}"
            )
        for name in (
            "pocket_radius",
            "pocket_window",
            "touch_window",
            "roll_time",
            "possession_timeout",
            "reach",
            "shoulder_height",
            "play_radius",
        ):
            check_positive(name, getattr(self, name))


@dataclass(frozen=True, kw_only=True)
class RefereeState:
    """Everything the referee remembers; immutable, so snapshots are free."""

    cfg: RefereeConfig
    score: tuple[int, int] = (0, 0)
    """Points of (red, blue)."""
    phase: Phase = Phase.DEAD_BALL
    server: int = 0
    """Robot serving (or about to)."""
    order_index: int = 0
    """Position of the designated server in `cfg.serve_order`."""
    attempt: int = 1
    """Serve attempt, 1 or 2."""
    possession: Team = Team.RED
    touches: int = 0
    """Touches of the team in possession since the ball last left the net."""
    last_toucher: int | None = None
    last_touch_time: float = -math.inf
    last_net_time: float = -math.inf
    net_since: float | None = None
    """Start of the ongoing net contact, if any [s]; a flickering contact counts from the start
    of its first piece (so a roll is called however its contact flickers)."""
    net_start: float = -math.inf
    """Start of the last net contact that was not a flicker of the one before [s]."""
    possession_start: float = 0.0
    serve_in_play: bool = False
    """The serve reached the net and nobody has touched it since."""
    winner: Team | None = None

    @property
    def receiver(self) -> int:
        """Robot diagonally across from the server."""
        return (self.server + 2) % NUM_ROBOTS

    @property
    def serving_team(self) -> Team:
        return ROBOT_TEAM[self.server]
