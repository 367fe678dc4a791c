"""Switching gravity mid-flight re-predicts the ball and re-plans the expected strike at once."""

from __future__ import annotations

import pytest

from server.match import Match, MatchConfig
from sim.events import AttemptEvent, AttemptResultEvent, ParamChangeEvent

TOGGLE = 1.323
"""A moment of seed 1's game when robot 3 is about to strike, 0.36 s before its planned contact
(found by trying, every 10 ms, the last 0.45 s before each planned strike of the first 40 s: 2 of
1315 such moments pass this test; most balls flown straight after gravity goes off are out of
every robot's reach or never reach the net, and such a ball now ends the point at once)."""
ROBOT = 3


def _play_until_result(match: Match, robot: int) -> tuple[list, AttemptResultEvent]:
    events: list = []
    while True:
        for e in match.tick():
            events.append(e)
            if isinstance(e, AttemptResultEvent) and e.robot == robot:
                return events, e


@pytest.mark.slow
def test_gravity_switched_off_mid_flight_replans_and_the_next_touch_succeeds(monkeypatch):
    match = Match(MatchConfig(seed=1))
    while match.time < TOGGLE - 1e-9:
        match.tick()
    old = match.strategy.state
    assert old.striker == ROBOT and old.t_hit is not None and 0.1 < old.t_hit - match.time < 0.45

    match.set_param("gravity", False)
    events, result = _play_until_result(match, ROBOT)
    change = next(i for i, e in enumerate(events) if isinstance(e, ParamChangeEvent))
    replanned = next(e for e in events[change:] if isinstance(e, AttemptEvent))
    assert replanned.robot == ROBOT
    # Planned from the tick of the change, one arm plan per tick: sent within a few ticks.
    assert 0.0 <= replanned.time - events[change].time <= 0.02
    assert replanned.t_hit != old.t_hit
    assert result.touched and result.success

    # The same moment without the re-plan: the strike planned for the old flight misses. The
    # seek goes back to the tick of the change, which the timeline applies again.
    match.seek(TOGGLE)
    monkeypatch.setattr(match.strategy, "replan", lambda *args: [])
    events, stale = _play_until_result(match, ROBOT)
    assert [(e.name, e.new) for e in events if isinstance(e, ParamChangeEvent)] == [
        ("gravity", False)
    ]
    assert not stale.success
