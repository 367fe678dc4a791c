"""``spikeball run``: play matches headless and print one JSON summary line.

With ``--seeds A-B`` every seed of the range is its own match of ``--games`` games, played in
``--jobs`` worker processes (each plays whole seeds, so the results are those of one job).
"""

from __future__ import annotations

import json
import multiprocessing
import re
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Annotated, Any

import tyro
from tyro.constructors import PrimitiveConstructorSpec

from server.match import Match, MatchConfig
from server.pacing import Pacer
from server.summary import add_counts, compute_summary, count_events, summarize_counts
from sim.config import check_count, check_range
from sim.events import Event, GameOverEvent, PointEvent, RallyVoidedEvent
from sim.params import MatchParams


@dataclass(frozen=True, kw_only=True)
class GameOptions:
    """The options of a match but its seed."""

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
        self.build_match_config(seed=0)

    def build_match_config(self, *, seed: int) -> MatchConfig:
        """The match these options describe with `seed` (``ValueError`` naming a bad one)."""
        params = MatchParams(
            ball_speed=self.ball_speed, gravity=self.gravity, pass_probability=self.pass_probability,
            aim_noise=self.aim_noise, realtime_factor=self.realtime_factor,
            points_to_win=self.points_to_win,
        )  # fmt: skip
        return MatchConfig(seed=seed, games=self.games, params=params)


@dataclass(frozen=True, kw_only=True)
class MatchOptions(GameOptions):
    """The options of a match, shared by `spikeball match` and `spikeball serve`."""

    seed: int = 0
    """Seed of the match's random generator."""

    def check(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        self.match_config()

    def match_config(self) -> MatchConfig:
        """The match these options describe (``ValueError`` naming a bad one)."""
        return self.build_match_config(seed=self.seed)


_SEEDS = re.compile(r"(\d+)(?:-(\d+))?")
# An integer option that may be left out (None), parsed and shown as a plain INT.
_OPTIONAL_INT = PrimitiveConstructorSpec(
    nargs=1, metavar="INT", instance_from_str=lambda args: int(args[0]),
    is_instance=lambda x: x is None or isinstance(x, int), str_from_instance=lambda x: [str(x)],
)  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class Run(GameOptions):
    """Play games headless (as fast as possible unless --realtime-factor is given)."""

    seed: Annotated[int | None, _OPTIONAL_INT] = None
    """Seed of the match's random generator; 0 when neither it nor --seeds is given."""
    seeds: Annotated[str | None, tyro.conf.arg(metavar="A-B")] = None
    """Play every seed of the range A-B (e.g. 1-20), each its own match of --games games."""
    jobs: int = 1
    """Worker processes playing the --seeds (each plays whole seeds), 1-64."""
    events: Path | None = None
    """Write every event to this file as JSON lines (with --seeds: tagged by seed, seed order)."""
    max_sim_time: float = 3600.0
    """Stop after this much simulated time even if games are unfinished [s] (per seed)."""
    quiet: bool = False
    """No progress lines."""

    def check(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        super().check()
        self.build_match_config(seed=self.seed or 0)
        check_range("max_sim_time", self.max_sim_time, 0.001, 1e7)
        check_count("jobs", self.jobs, 1, 64)
        if self.seeds is not None and self.seed is not None:
            raise ValueError("`seeds` and `seed` exclude each other: give one of them")
        if self.seeds is not None:
            self.seed_range()
        elif self.jobs > 1:
            raise ValueError(f"`jobs` {self.jobs} needs `seeds` (a job plays whole seeds)")
        if self.events is not None and not self.events.parent.is_dir():
            raise ValueError(f"`events` folder {str(self.events.parent)!r} does not exist")

    def seed_range(self) -> range:
        """The seeds of `seeds` (``ValueError`` naming it unless it is A or A-B with A <= B)."""
        found = _SEEDS.fullmatch(self.seeds or "")
        first, last = (int(found[1]), int(found[2] or found[1])) if found else (1, 0)
        if not first <= last < 2**63 or last - first >= 100_000:
            raise ValueError(
                f"`seeds` must be A-B with 0 <= A <= B < 2^63 and at most 100000 seeds "
                f"(e.g. 1-20), got {self.seeds!r}"
            )
        return range(first, last + 1)


def summarize(match: Match, wall: float) -> dict:
    """The JSON summary of a finished (or stopped) run."""
    summary = compute_summary(match.events, scores=_scores(match), sim_seconds=match.time,
                              wall_seconds=wall)  # fmt: skip
    return {"games_finished": len(match.scores), **summary}


def _scores(match: Match) -> list[tuple[int, int]]:
    """Every game's score, the unfinished one's last."""
    return [*match.scores, *(() if match.finished else (match.referee.score,))]


_PIECE = 50  # Ticks per `Match.advance` call (the pacing follows each call).


def _play(cmd: Run, match: Match, on_event: Callable[[Event], None]) -> float:
    """Play `match` to its end (or `cmd.max_sim_time`); the wall time it took [s]."""
    pacer = Pacer()
    start = time.perf_counter()
    while not match.finished and match.time < cmd.max_sim_time:
        for event in match.advance(match.count_ticks_before(cmd.max_sim_time, at_most=_PIECE)):
            on_event(event)
        pacer.update(match.time, match.params.realtime_factor)
    return time.perf_counter() - start


def run_matches(cmd: Run) -> int:
    """Build the match from `cmd`, play it, print progress and the summary."""
    if cmd.seeds is not None:
        return run_seeds(cmd)
    sink = cmd.events.open("w") if cmd.events is not None else None
    match = Match(cmd.build_match_config(seed=cmd.seed or 0))
    start = time.perf_counter()

    def on_event(event: Event) -> None:
        if sink is not None:
            sink.write(json.dumps(event.to_dict()) + "\n")
        if not cmd.quiet and isinstance(event, _PROGRESS):
            wall = time.perf_counter() - start
            print(_progress(match, event, wall), file=sys.stderr, flush=True)

    try:
        _play(cmd, match, on_event)
    finally:
        if sink is not None:
            sink.close()
    print(json.dumps(summarize(match, time.perf_counter() - start)))
    return 0


def play_seed(cmd: Run, seed: int) -> dict[str, Any]:
    """Play the match of `seed` (in a worker process or this one); what the parent needs of it."""
    match = Match(cmd.build_match_config(seed=seed))
    lines: list[str] = []
    if cmd.events is not None:
        wall = _play(cmd, match, lambda e: lines.append(json.dumps({"seed": seed, **e.to_dict()})))
    else:
        wall = _play(cmd, match, lambda e: None)
    return {
        "summary": {"seed": seed, **summarize(match, wall)},
        "counts": count_events(match.events),
        "scores": _scores(match),
        "events": lines,
    }


def _play_seeds(cmd: Run, seeds: range, jobs: int) -> Iterator[dict[str, Any]]:
    """Each seed's `play_seed` result, as they finish."""
    play = partial(play_seed, cmd)
    if jobs == 1:
        yield from map(play, seeds)
        return
    with multiprocessing.get_context("spawn").Pool(jobs) as pool:
        yield from pool.imap_unordered(play, seeds)


def run_seeds(cmd: Run) -> int:
    """Play every seed of `cmd.seeds` in `cmd.jobs` processes; a line per seed, the summary."""
    seeds = cmd.seed_range()
    jobs = min(cmd.jobs, len(seeds))
    sink = cmd.events.open("w") if cmd.events is not None else None
    done: dict[int, dict[str, Any]] = {}
    written = seeds.start  # Events go out in seed order, each seed once all before it are in.
    start = time.perf_counter()
    try:
        for result in _play_seeds(cmd, seeds, jobs):
            seed = result["summary"]["seed"]
            done[seed] = result
            if not cmd.quiet:
                wall = time.perf_counter() - start
                print(_seed_line(result["summary"], len(done), len(seeds), wall), file=sys.stderr,
                      flush=True)  # fmt: skip
            while sink is not None and written in done:
                sink.writelines(line + "\n" for line in done[written]["events"])
                written += 1
    finally:
        if sink is not None:
            sink.close()
    wall = time.perf_counter() - start
    ordered = [done[s] for s in seeds]
    per_seed = [r["summary"] for r in ordered]
    games = sum(s["games_finished"] for s in per_seed)
    total = summarize_counts(
        add_counts(r["counts"] for r in ordered),
        scores=[score for r in ordered for score in r["scores"]],
        sim_seconds=sum(s["sim_seconds"] for s in per_seed), wall_seconds=wall,
    )  # fmt: skip
    print(json.dumps({
        "seeds": [seeds.start, seeds.stop - 1], "jobs": jobs, "games_finished": games, **total,
        "games_per_hour": round(games * 3600.0 / wall, 1), "per_seed": per_seed,
    }))  # fmt: skip
    return 0


_PROGRESS = (PointEvent, GameOverEvent, RallyVoidedEvent)


def _seed_line(summary: dict[str, Any], n_done: int, n_seeds: int, wall: float) -> str:
    scores = ", ".join(f"red {red} - blue {blue}" for red, blue in summary["scores"])
    return (
        f"[seed {summary['seed']}: {n_done}/{n_seeds} done, wall={wall:6.1f} s] {scores}; "
        f"{summary['points']} points, hit success {summary['hit_success_rate']:.4f}, "
        f"{summary['mean_touches_per_point']:.2f} touches per point, "
        f"{summary['realtime_factor']:.2f}x real time"
    )


def _progress(match: Match, event: Event, wall: float) -> str:
    t = f"[game {match.game} t={match.time:7.1f} s wall={wall:6.1f} s]"
    if isinstance(event, PointEvent):
        red, blue = event.score
        return f"{t} point {event.team.value:>4} ({event.reason}): red {red} - blue {blue}"
    if isinstance(event, GameOverEvent):
        return f"{t} game over: {event.winner.value} wins {event.score[0]}-{event.score[1]}"
    assert isinstance(event, RallyVoidedEvent)
    return f"{t} rally voided: {event.reason}"
