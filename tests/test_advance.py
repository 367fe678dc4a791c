"""`Match.advance` plays exactly the ticks `tick` plays, one by one: events, state and tick count.

`advance` steps the ticks in which only physics can happen in one call of `Physics.step`; these
tests play the same match both ways, with the things that end such a stretch on the way: contact
events, commands, keyframes and a seek, a physics blow-up.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from server.match import Match, MatchConfig


def _tick(match: Match, ticks: int) -> list[dict]:
    return [e.to_dict() for _ in range(ticks) for e in match.tick()]


def _advance(match: Match, ticks: int) -> list[dict]:
    return [e.to_dict() for e in match.advance(ticks)]


def _same_state(a: Match, b: Match) -> bool:
    return a.tick_count == b.tick_count and np.array_equal(
        a.physics.snapshot().state, b.physics.snapshot().state
    )


@pytest.mark.slow
def test_advance_plays_the_same_points_as_tick_by_tick():
    one, many = Match(MatchConfig(seed=2)), Match(MatchConfig(seed=2))
    calls = []
    step = many.physics.step
    many.physics.step = lambda *args, **kw: calls.append(1) or step(*args, **kw)
    events = _tick(one, 9000)
    assert _advance(many, 9000) == events
    assert len(calls) < 9000 / 5  # Most ticks were stepped in stretches.
    assert sum(e["type"] == "point" for e in events) >= 1  # Serves, rallies, a point at least.
    assert _same_state(one, many)
    assert [e.to_dict() for e in many.events] == [e.to_dict() for e in one.events]


def test_advance_applies_commands_and_replays_them_after_a_seek_as_tick_by_tick():
    one, many = Match(MatchConfig(seed=3)), Match(MatchConfig(seed=3))
    got = {}
    for match, play in ((one, _tick), (many, _advance)):
        events = play(match, 1500)
        match.set_param("ball_speed", 1.4)
        events += play(match, 1500)
        match.seek(2.0)  # Replays the command at its tick, as the first time.
        events += play(match, 1500)
        got[play] = events
    assert got[_advance] == got[_tick]
    assert any(e["type"] == "param_change" for e in got[_tick])
    assert _same_state(one, many)


def test_advance_voids_a_rally_at_the_tick_where_the_ball_blows_up():
    one, many = Match(MatchConfig(seed=1)), Match(MatchConfig(seed=1))
    got = {}
    for match, play in ((one, _tick), (many, _advance)):
        events = play(match, 2500)
        dof = match.physics.model.joint("ball").dofadr[0]
        match.physics.data.qvel[dof : dof + 3] = (0.0, 0.0, 400.0)  # Over the speed limit.
        events += play(match, 500)
        got[play] = events
    voided = [e for e in got[_tick] if e["type"] == "rally_voided"]
    assert len(voided) == 1 and voided[0]["time"] == pytest.approx(2.501)
    assert got[_advance] == got[_tick]
    assert _same_state(one, many)


def test_quiet_ticks_end_before_every_deadline():
    from server.quiet_ticks import compute_quiet_ticks

    def quiet(now, starts=(), ends=(), commands=10**9):
        return compute_quiet_ticks(now=now, timestep=0.001, starts=starts, ends=ends,
                                   commands=commands)  # fmt: skip

    assert quiet(1.001) == 10**9 and quiet(1.001, commands=25) == 25  # Control steps included.
    assert quiet(1.001, starts=(1.005,)) == 3  # Ticks starting at 1.001-1.003 (conservative).
    assert quiet(1.001, ends=(1.005,)) == 2  # Ticks ending at 1.002 and 1.003.
    assert quiet(1.001, commands=0) == 0 and quiet(1.001, starts=(0.5,)) == 0
    assert quiet(1.001, starts=(-math.inf,)) == 0  # A first keyframe, due at once.


def test_advance_voids_a_rally_at_the_control_step_whose_controller_fails_as_tick_by_tick():
    one, many = Match(MatchConfig(seed=1)), Match(MatchConfig(seed=1))
    got = {}
    for match, play in ((one, _tick), (many, _advance)):
        events = play(match, 2500)
        law, update = match.driver.joint, match.driver.joint.update  # At every control step.
        failed = []

        def failing(ddq, update=update, failed=failed, physics=match.physics):
            if physics.time > 2.5355 and not failed:  # Inside a stretch, 3 control steps on.
                failed.append(physics.time)
                raise RuntimeError("injected controller failure")
            return update(ddq)

        law.update = failing
        events += play(match, 100)
        law.update = update
        events += play(match, 400)
        got[play] = events
    voided = [e for e in got[_tick] if e["type"] == "rally_voided"]
    assert len(voided) == 1 and voided[0]["time"] == pytest.approx(2.541)
    assert "injected controller failure" in voided[0]["reason"]
    assert got[_advance] == got[_tick]
    assert _same_state(one, many)


def test_advance_that_stops_when_planning_leaves_each_planning_step_to_the_next_call():
    one, many = Match(MatchConfig(seed=2)), Match(MatchConfig(seed=2))
    events = _tick(one, 3000)
    got, calls, stops = [], 0, 0
    while many.tick_count < 3000:
        before = many.tick_count
        n = min(20, 3000 - before)
        got += [e.to_dict() for e in many.advance(n, stop_when_planning=True)]
        calls += 1
        if many.tick_count - before < n:  # Stopped early: a planning step is next.
            assert many.strategy.busy
            stops += 1
    assert got == events and _same_state(one, many)
    assert stops >= 5 and calls < 3000 / 5
