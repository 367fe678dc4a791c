"""The summary of a run: what the event log says happened, counted."""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence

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
    points = [e for e in events if isinstance(e, PointEvent)]
    touches = sum(1 for e in events if isinstance(e, TouchEvent))
    results = [e for e in events if isinstance(e, AttemptResultEvent)]
    rallies = sum(1 for e in events if isinstance(e, ServeEvent) and e.attempt == 1)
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
    successes = sum(r.success for r in results)
    return {
        "scores": [list(s) for s in scores],
        "points": len(points),
        "rallies": rallies,
        "touches": touches,
        "mean_touches_per_point": round(touches / len(points), 3) if points else 0.0,
        "attempts": len(results),
        "hit_success_rate": round(successes / len(results), 4) if results else 0.0,
        "balls_not_attempted": not_attempted,
        "points_on_serve": sum(1 for n in per_point if n <= 1),
        "points_on_return": sum(1 for n in per_point if n == 2),
        "voided_rallies": sum(1 for e in events if isinstance(e, RallyVoidedEvent)),
        "point_reasons": dict(Counter(p.reason for p in points).most_common()),
        "sim_seconds": round(sim_seconds, 3),
        "wall_seconds": round(wall_seconds, 3),
        "realtime_factor": round(sim_seconds / wall_seconds, 3) if wall_seconds > 0 else 0.0,
    }
