"""Hit-success bookkeeping: did each attempt touch the ball and do what its intent planned?"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from sim.constants import partner
from sim.events import (
    AttemptEvent,
    AttemptResultEvent,
    Event,
    GroundEvent,
    Intent,
    NetEvent,
    RimEvent,
    TouchEvent,
)

_CONTACTS = (TouchEvent, NetEvent, RimEvent, GroundEvent)


@dataclass(frozen=True, kw_only=True)
class OpenAttempt:
    """An attempt not resolved yet."""

    attempt: AttemptEvent
    """The ``attempt`` event that opened it."""
    touched: bool = False
    """Its robot has touched the ball."""


class AttemptLog:
    """Open attempts of the rally and their results.

    An attempt succeeds when its robot touches the ball and the next contact is what the intent
    planned: the net inside the rim (spike, serve) or the partner's touch (pass). A ball no robot
    can reach is no attempt.
    """

    def __init__(self, rim_inner: float) -> None:
        self.rim_inner = rim_inner
        """Radius inside which a net contact counts as on the net [m]."""
        self.open: tuple[OpenAttempt, ...] = ()
        """Attempts not resolved yet, oldest first (immutable: snapshots share it)."""

    def update_started(self, events: list[AttemptEvent]) -> None:
        """Open the attempts `events`; a re-plan supersedes attempts not touched yet."""
        for event in events:
            kept = tuple(a for a in self.open if a.touched)
            self.open = (*kept, OpenAttempt(attempt=event))

    def update(self, game_events: list[Event], now: float) -> list[Event]:
        """Resolve attempts on the contacts in `game_events`.

        Returns the events to emit: `game_events` with each touch labelled with the intent and
        target of its robot's open attempt, followed by the ``attempt_result`` events.
        """
        labelled: list[Event] = []
        results: list[Event] = []
        for event in game_events:
            if isinstance(event, _CONTACTS):
                for entry in self.open:
                    if entry.touched:
                        results.append(self._finish(entry, event, now))
                    elif isinstance(event, TouchEvent) and event.robot == entry.attempt.robot:
                        self._replace(entry, replace(entry, touched=True))
                        attempt = entry.attempt
                        event = replace(event, intent=attempt.intent, target=attempt.target)
            labelled.append(event)
        return labelled + results

    def update_rally_over(self, now: float) -> list[Event]:
        """The point ended: every open attempt failed; returns their results."""
        return [self._finish(entry, None, now) for entry in self.open]

    def _replace(self, entry: OpenAttempt, new: OpenAttempt) -> None:
        self.open = tuple(new if a is entry else a for a in self.open)

    def _finish(self, entry: OpenAttempt, next_event: Event | None, now: float) -> Event:
        self.open = tuple(a for a in self.open if a is not entry)
        attempt = entry.attempt
        ok = False
        if entry.touched and next_event is not None:
            if attempt.intent in (Intent.SPIKE, Intent.SERVE):
                ok = isinstance(next_event, NetEvent) and (
                    math.hypot(*next_event.pos[:2]) < self.rim_inner
                )
            else:
                ok = isinstance(next_event, TouchEvent) and next_event.robot == partner(
                    attempt.robot
                )
        return AttemptResultEvent(time=now, robot=attempt.robot, intent=attempt.intent,
                                  touched=entry.touched, success=ok)  # fmt: skip
