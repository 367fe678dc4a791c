"""The summary of a run: what the event log says happened, counted."""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Sequence
from typing import Any

from server.play_figures import count_play, summarize_play
from sim.events import (
    AttemptEvent,
    AttemptResultEvent,
    Event,
    NetEvent,
    PointEvent,
    RallyVoidedEvent,
    ServeEvent,
    TouchEvent,
)

_PLAY = ("passes", "possessions", "possessions_touched", "first_touch_passes", "feeds_on_net",
         "feeds_returned", "point_seconds")  # fmt: skip
"""Play counts (`server.play_figures`) reported as they are."""


def compute_summary(
    events: Sequence[Event],
    *,
    scores: Sequence[tuple[int, int]],
    sim_seconds: float,
    wall_seconds: float,
) -> dict:
    """The JSON summary of a run whose events are `events` and whose games ended `scores`.

    `scores` lists every game's (red, blue), the unfinished one last if the run stopped early.
    ``hit_success_rate`` counts only attempts (a robot was sent to play the ball);
    ``balls_not_attempted`` counts the points lost with no robot sent after the ball last left
    the net, which that rate leaves out.
    """
    return summarize_counts(
        count_events(events), scores=scores, sim_seconds=sim_seconds, wall_seconds=wall_seconds
    )


def count_events(events: Sequence[Event]) -> dict[str, Any]:
    """What the summary counts in `events`, as plain sums (`add_counts` adds several runs')."""
    points = [e for e in events if isinstance(e, PointEvent)]
    results = [e for e in events if isinstance(e, AttemptResultEvent)]
    per_point: list[int] = []
    rally_touches, not_attempted, attempted_since_net = 0, 0, False
    for e in events:
        if isinstance(e, TouchEvent):
            rally_touches += 1
        elif isinstance(e, (NetEvent, ServeEvent)):
            attempted_since_net = False
        elif isinstance(e, AttemptEvent):
            attempted_since_net = True
        elif isinstance(e, PointEvent):
            per_point.append(rally_touches)
            not_attempted += not attempted_since_net
            rally_touches, attempted_since_net = 0, False
        elif isinstance(e, RallyVoidedEvent):
            rally_touches, attempted_since_net = 0, False
    return {
        "points": len(points),
        "rallies": sum(1 for e in events if isinstance(e, ServeEvent) and e.attempt == 1),
        "touches": sum(1 for e in events if isinstance(e, TouchEvent)),
        "attempts": len(results),
        "successes": sum(r.success for r in results),
        "balls_not_attempted": not_attempted,
        "points_on_serve": sum(1 for n in per_point if n <= 1),
        "points_on_return": sum(1 for n in per_point if n == 2),
        "voided_rallies": sum(1 for e in events if isinstance(e, RallyVoidedEvent)),
        "point_reasons": Counter(p.reason for p in points),
        **count_play(events),
    }


def add_counts(counts: Iterable[dict[str, Any]]) -> dict[str, Any]:
    """The counts of several runs taken together (each from `count_events`)."""
    total = count_events(())
    for c in counts:
        for key, value in c.items():
            total[key] = total[key] + value
    return total


def summarize_counts(
    counts: dict[str, Any],
    *,
    scores: Sequence[tuple[int, int]],
    sim_seconds: float,
    wall_seconds: float,
) -> dict:
    """The JSON summary of runs that counted `counts` (see `compute_summary`)."""
    points, touches, attempts = counts["points"], counts["touches"], counts["attempts"]
    return {
        "scores": [list(s) for s in scores],
        "points": points,
        "rallies": counts["rallies"],
        "touches": touches,
        "mean_touches_per_point": round(touches / points, 3) if points else 0.0,
        "attempts": attempts,
        "hit_success_rate": round(counts["successes"] / attempts, 4) if attempts else 0.0,
        "balls_not_attempted": counts["balls_not_attempted"],
        "points_on_serve": counts["points_on_serve"],
        "points_on_return": counts["points_on_return"],
        "voided_rallies": counts["voided_rallies"],
        **{k: counts[k] for k in _PLAY},
        **summarize_play(counts),
        "point_reasons": dict(counts["point_reasons"].most_common()),
        "sim_seconds": round(sim_seconds, 3),
        "wall_seconds": round(wall_seconds, 3),
        "realtime_factor": round(sim_seconds / wall_seconds, 3) if wall_seconds > 0 else 0.0,
    }
