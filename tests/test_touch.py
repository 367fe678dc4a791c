"""How touches are planned: step by step, no step holding a tick for more than one try's work."""

from __future__ import annotations

import control.touch as touch_module
from control.ball.strike import NoStrike
from server.match import Match, MatchConfig


def test_each_planning_step_makes_at_most_one_strike_try_that_finds_no_strike(monkeypatch):
    real = touch_module.compute_strike
    misses = [0]

    def counted(*args, **kwargs):
        strike = real(*args, **kwargs)
        misses[0] += isinstance(strike, NoStrike)
        return strike

    monkeypatch.setattr(touch_module, "compute_strike", counted)
    match = Match(MatchConfig(seed=0))
    strategy = match.strategy
    step = strategy.continue_planning
    per_step: list[int] = []

    def one_step(obs):
        misses[0] = 0
        out = step(obs)
        per_step.append(misses[0])
        return out

    monkeypatch.setattr(strategy, "continue_planning", one_step)
    while match.time < 30.0:
        match.tick()
    assert sum(per_step) >= 5  # Tries without a strike happened,
    assert max(per_step) == 1  # one per planning step at most.
