"""Play that looks like Spikeball: a short seeded game per gravity setting, every first touch
meant as a pass (``pass_probability`` 1), judged from its event log."""

from __future__ import annotations

import pytest

from server.match import Match, MatchConfig
from server.play_figures import compute_play_figures
from sim.events import AttemptResultEvent
from sim.params import MatchParams

SECONDS = 20.0


@pytest.mark.slow
@pytest.mark.parametrize(("seed", "gravity", "least_share"), [(7, True, 0.8), (6, False, 0.85)])
def test_first_touches_are_completed_passes_and_strikes_hit(seed, gravity, least_share):
    params = MatchParams(gravity=gravity, pass_probability=1.0)
    match = Match(MatchConfig(seed=seed, params=params))
    events = []
    while match.time < SECONDS:
        events.extend(match.tick())
    figures = compute_play_figures(events)
    results = [e for e in events if isinstance(e, AttemptResultEvent)]
    assert figures["possessions_touched"] >= 8
    assert figures["pass_share"] >= least_share
    assert figures["possessions_per_point"] > 2.0
    assert sum(r.success for r in results) >= 0.95 * len(results) > 0
