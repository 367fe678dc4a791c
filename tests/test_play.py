"""Play that looks like Spikeball: a short seeded game per configuration (pass probability 0.6
and 1, gravity on and off), judged from its event log: the first touches after the serve are
completed passes about as often as the pass probability says, and the strikes hit."""

from __future__ import annotations

import pytest

from server.match import Match, MatchConfig
from server.play_figures import compute_play_figures
from sim.events import AttemptResultEvent, PointEvent, RallyVoidedEvent
from sim.params import MatchParams

SECONDS = 30.0


@pytest.mark.slow
@pytest.mark.parametrize(
    ("seed", "gravity", "pass_probability"),
    [(7, True, 1.0), (7, True, 0.6), (6, False, 1.0), (9, False, 0.6)],
)
def test_first_touches_are_passes_as_often_as_asked_and_strikes_hit(
    seed, gravity, pass_probability
):
    params = MatchParams(gravity=gravity, pass_probability=pass_probability)
    match = Match(MatchConfig(seed=seed, params=params))
    events = []
    while match.time < SECONDS:
        events.extend(match.tick())
    figures = compute_play_figures(events)
    results = [e for e in events if isinstance(e, AttemptResultEvent)]
    assert figures["possessions_touched"] >= 10
    # A short game: the goal (0.9 p over 20 full games) less the noise of ~15 possessions.
    assert figures["pass_share"] >= 0.7 * pass_probability
    assert sum(r.success for r in results) >= 0.95 * len(results) > 0
    assert not any(isinstance(e, RallyVoidedEvent) for e in events)
    points = [e for e in events if isinstance(e, PointEvent)]
    assert points and all(p.reason != "possession_timeout" for p in points)
