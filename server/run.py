"""``spikeball run``: play matches headless and print one JSON summary line."""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from server.match import Match, MatchConfig
from server.pacing import Pacer
from server.summary import compute_summary
from sim.config import check_range
from sim.events import Event, GameOverEvent, PointEvent, RallyVoidedEvent
from sim.params import MatchParams


@dataclass(frozen=True, kw_only=True)
class MatchOptions:
    """The options of a match, shared by `spikeball run` and `spikeball match`."""

    seed: int = 0
    """Seed of the match's random generator."""
    games: int = 1
    """Games to play."""
    points_to_win: int = 21
    """Points that win a game (won by 2), 1-99."""
    ball_speed: float = 1.0
    """Factor on serve and spike speeds, 0.25-3."""
    gravity: bool = True
    """Gravity on (--gravity) or off (--no-gravity)."""
    pass_probability: float = 0.6
    """Probability that a team's first touch is a pass, 0-1."""
    aim_noise: float = 0.02
    """Standard deviation of the aim error, 0-0.2 [m]."""
    realtime_factor: float = 0.0
    """Pacing (1 = real time); 0 runs as fast as possible; 0-100."""

    def check(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        self.match_config()

    def match_config(self) -> MatchConfig:
        """The match these options describe (``ValueError`` naming a bad one)."""
        params = MatchParams(
            ball_speed=self.ball_speed, gravity=self.gravity, pass_probability=self.pass_probability,
            aim_noise=self.aim_noise, realtime_factor=self.realtime_factor,
            points_to_win=self.points_to_win,
        )  # fmt: skip
        return MatchConfig(seed=self.seed, games=self.games, params=params)


@dataclass(frozen=True, kw_only=True)
class Run(MatchOptions):
    """Play games headless (as fast as possible unless --realtime-factor is given)."""

    events: Path | None = None
    """Write every event to this file as JSON lines."""
    max_sim_time: float = 3600.0
    """Stop after this much simulated time even if games are unfinished [s]."""
    quiet: bool = False
    """No progress lines."""

    def check(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        super().check()
        check_range("max_sim_time", self.max_sim_time, 0.001, 1e7)
        if self.events is not None and not self.events.parent.is_dir():
            raise ValueError(f"`events` folder {str(self.events.parent)!r} does not exist")


def summarize(match: Match, wall: float) -> dict:
    """The JSON summary of a finished (or stopped) run."""
    scores = list(match.scores)
    if not match.finished:
        scores.append(match.referee.score)
    summary = compute_summary(match.events, scores=scores, sim_seconds=match.time,
                              wall_seconds=wall)  # fmt: skip
    return {"games_finished": len(match.scores), **summary}


def run_matches(cmd: Run) -> int:
    """Build the match from `cmd`, play it, print progress and the summary."""
    sink = cmd.events.open("w") if cmd.events is not None else None
    match = Match(cmd.match_config())
    pacer = Pacer()
    start = time.perf_counter()
    try:
        while not match.finished and match.time < cmd.max_sim_time:
            for event in match.tick():
                if sink is not None:
                    sink.write(json.dumps(event.to_dict()) + "\n")
                if not cmd.quiet and isinstance(event, _PROGRESS):
                    print(
                        _progress(match, event, time.perf_counter() - start),
                        file=sys.stderr,
                        flush=True,
                    )
            pacer.update(match.time, match.params.realtime_factor)
    finally:
        if sink is not None:
            sink.close()
    print(json.dumps(summarize(match, time.perf_counter() - start)))
    return 0


_PROGRESS = (PointEvent, GameOverEvent, RallyVoidedEvent)


def _progress(match: Match, event: Event, wall: float) -> str:
    t = f"[game {match.game} t={match.time:7.1f} s wall={wall:6.1f} s]"
    if isinstance(event, PointEvent):
        red, blue = event.score
        return f"{t} point {event.team.value:>4} ({event.reason}): red {red} - blue {blue}"
    if isinstance(event, GameOverEvent):
        return f"{t} game over: {event.winner.value} wins {event.score[0]}-{event.score[1]}"
    assert isinstance(event, RallyVoidedEvent)
    return f"{t} rally voided: {event.reason}"
