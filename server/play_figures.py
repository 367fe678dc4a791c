"""How the play looked, counted from the event log: passes, possessions, feed returns.

A possession after the serve begins when the ball, coming from a robot, lands on the net (and the
landing is no fault); its first touch is a completed pass when the touch was meant as a pass and
the next touch is the partner's. A feed is a spike whose ``attempt`` says ``aim: feed``; it lands
on the net when its attempt succeeds, and it is returned when the defending team touches the ball
next. A point lasts from its first serve (the toss) to the point's event; a voided rally's time
is left out (its point is served again).
"""

from __future__ import annotations

from collections.abc import Sequence

from sim.constants import ROBOT_TEAM, other_team
from sim.events import (
    Aim,
    AttemptEvent,
    AttemptResultEvent,
    Event,
    FaultEvent,
    Intent,
    NetEvent,
    PointEvent,
    RallyVoidedEvent,
    ServeEvent,
    Team,
    TouchEvent,
)


def compute_play_figures(events: Sequence[Event]) -> dict:
    """`count_play` of `events` with its shares (`summarize_play`)."""
    counts = count_play(events)
    return {**counts, **summarize_play(counts)}


def summarize_play(counts: dict) -> dict:
    """The shares of play counts (from `count_play`, or several runs' added up):
    ``pass_share`` (first-touch passes of the touched possessions), ``possessions_per_point``
    (the serve's included), ``feed_return_rate`` (feeds returned of those on the net) and
    ``mean_point_seconds`` (first serve to point) [s]."""
    touched, points, feeds = counts["possessions_touched"], counts["points"], counts["feeds_on_net"]
    return {
        "pass_share": round(counts["first_touch_passes"] / touched, 4) if touched else 0.0,
        "possessions_per_point": (
            round((counts["possessions"] + points) / points, 3) if points else 0.0
        ),
        "feed_return_rate": round(counts["feeds_returned"] / feeds, 4) if feeds else 0.0,
        "mean_point_seconds": round(counts["point_seconds"] / points, 3) if points else 0.0,
    }


def count_play(events: Sequence[Event]) -> dict:
    """Play counts of `events` as plain sums (see the module docstring): ``passes`` (touches
    meant as passes), ``possessions`` (after the serve), ``possessions_touched`` (of those, the
    team touched the ball), ``first_touch_passes`` (possessions whose first touch is a completed
    pass), ``points``, ``feeds_on_net`` and ``feeds_returned``."""
    passes = possessions = touched = first_passes = points = 0
    feeds_on_net = feeds_returned = 0
    aims: dict[int, Aim | None] = {}
    first: TouchEvent | None = None  # First touch of the current possession, until judged.
    in_possession = False
    awaiting: Team | None = None  # The defending team of a feed that landed on the net.
    last_touch: TouchEvent | None = None
    pending_net = False
    point_seconds, point_start = 0.0, None
    for k, e in enumerate(events):
        if pending_net:  # A net landing is a new possession unless it is a fault.
            pending_net = False
            if not (isinstance(e, FaultEvent) and e.time == events[k - 1].time):
                possessions += 1
                in_possession, first = True, None
        if isinstance(e, AttemptEvent):
            aims[e.robot] = e.aim
        elif isinstance(e, TouchEvent):
            passes += e.intent is Intent.PASS
            if awaiting is not None:
                feeds_returned += e.team is awaiting
                awaiting = None
            if in_possession and first is None:
                first = e
                touched += 1
            elif first is not None:
                first_passes += (
                    first.intent is Intent.PASS and e.team is first.team and e.robot != first.robot
                )
                first, in_possession = None, False
            last_touch = e
        elif isinstance(e, NetEvent):
            pending_net = last_touch is not None
            first, in_possession, last_touch = None, False, None
        elif isinstance(e, AttemptResultEvent):
            if e.intent is Intent.SPIKE and e.success and aims.get(e.robot) is Aim.FEED:
                feeds_on_net += 1
                awaiting = other_team(ROBOT_TEAM[e.robot])
        elif isinstance(e, (PointEvent, ServeEvent, RallyVoidedEvent)):
            points += isinstance(e, PointEvent)
            if isinstance(e, ServeEvent) and point_start is None:
                point_start = e.time
            elif isinstance(e, PointEvent) and point_start is not None:
                point_seconds += e.time - point_start
                point_start = None
            elif isinstance(e, RallyVoidedEvent):
                point_start = None
            first, in_possession, last_touch, awaiting = None, False, None, None
    return {
        "passes": passes,
        "possessions": possessions,
        "possessions_touched": touched,
        "first_touch_passes": first_passes,
        "points": points,
        "feeds_on_net": feeds_on_net,
        "feeds_returned": feeds_returned,
        "point_seconds": round(point_seconds, 6),
    }
