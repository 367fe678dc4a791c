"""The match loop: determinism, live parameters, surviving blow-ups (rewind: test_rewind.py)."""

from __future__ import annotations

import json

import mujoco
import numpy as np
import pytest

from server.match import Match, MatchConfig
from sim.events import (
    GameOverEvent,
    ParamChangeEvent,
    PointEvent,
    RallyVoidedEvent,
    ServeEvent,
    TouchEvent,
    event_from_dict,
)
from sim.params import MatchParams


def _run(match: Match, seconds: float) -> None:
    end = match.time + seconds
    while match.time < end - 1e-9 and not match.finished:
        match.tick()


def _state(match: Match) -> np.ndarray:
    return match.snapshot().physics.state.copy()


@pytest.fixture(scope="module")
def played() -> Match:
    """A match played for 15 s of sim time (shared: tests must not advance it)."""
    match = Match(MatchConfig(seed=3))
    _run(match, 15.0)
    return match


def test_match_plays_points_with_serves_touches_and_attempts(played):
    kinds = {e.type for e in played.events}
    assert {"serve", "attempt", "touch", "net", "point"} <= kinds
    assert played.referee.score[0] + played.referee.score[1] >= 1
    for e in played.events:  # JSON-serialisable, and read back as the same event.
        assert event_from_dict(json.loads(json.dumps(e.to_dict()))) == e
    times = [e.time for e in played.events]
    assert times == sorted(times)


def test_same_seed_gives_the_same_events_and_state(played):
    again = Match(MatchConfig(seed=3))
    _run(again, 15.0)
    assert again.events == played.events
    assert np.array_equal(_state(again), _state(played))


def test_dead_balls_stepped_without_contact_events_play_as_if_tracked(played, monkeypatch):
    untracked = []
    step = played.physics.step.__func__

    def tracked_step(self, *args, track=True, **kwargs):
        untracked.append(not track)
        return step(self, *args, track=True, **kwargs)

    monkeypatch.setattr(type(played.physics), "step", tracked_step)
    again = Match(MatchConfig(seed=3))
    _run(again, 15.0)
    assert any(untracked) and not all(untracked)  # The match asked for both, got tracking.
    assert again.events == played.events
    assert np.array_equal(_state(again), _state(played))


def test_other_seed_gives_another_game(played):
    other = Match(MatchConfig(seed=4))
    _run(other, 3.0)
    assert other.events != played.events[: len(other.events)]


def test_seek_outside_the_history_is_rejected_and_nothing_changes(played):
    before = (played.time, len(played.events))
    with pytest.raises(ValueError, match="outside the recorded history"):
        played.seek(played.time + 5.0)
    with pytest.raises(ValueError, match="outside the recorded history"):
        played.seek(-1.0)
    assert (played.time, len(played.events)) == before


def test_parameter_change_is_an_event_and_takes_effect():
    match = Match(MatchConfig(seed=1))
    _run(match, 1.0)
    match.set_param("gravity", False)
    match.set_param("ball_speed", 1.5)
    events = match.tick()
    changes = [e for e in events if isinstance(e, ParamChangeEvent)]
    assert [(c.name, c.new) for c in changes] == [("gravity", False), ("ball_speed", 1.5)]
    assert not match.physics.gravity_on and match.params.ball_speed == 1.5


@pytest.mark.parametrize(("name", "value"), [("ball_speed", 5.0), ("gravity", "no"), ("warp", 1)])
def test_bad_parameter_is_rejected_and_nothing_changes(name, value):
    match = Match(MatchConfig(seed=1))
    with pytest.raises(ValueError):
        match.set_param(name, value)
    assert match.params == MatchParams()
    assert not [e for e in match.tick() if isinstance(e, ParamChangeEvent)]


def test_physics_blow_up_voids_the_rally_and_play_goes_on():
    match = Match(MatchConfig(seed=2))
    _run(match, 2.0)
    score = match.referee.score
    match.physics.data.qvel[match.physics.dof_idx[0, 3]] = np.nan
    events = match.tick()
    assert [e.type for e in events if isinstance(e, RallyVoidedEvent)] == ["rally_voided"]
    assert match.referee.score == score
    _run(match, 5.0)
    assert np.isfinite(match.physics.data.qpos).all()
    assert any(isinstance(e, ServeEvent) and e.time > match.time - 5.0 for e in match.events)


def test_match_config_rejects_bad_games_count():
    with pytest.raises(ValueError, match="`games`"):
        MatchConfig(games=0)


def test_a_failing_controller_voids_the_rally_and_the_loop_survives(monkeypatch):
    match = Match(MatchConfig(seed=2))
    _run(match, 1.0)
    real = match.driver.compute_torques
    calls = {"n": 0}

    def flaky():
        calls["n"] += 1
        if calls["n"] == 1:
            raise RuntimeError("injected controller fault")
        return real()

    monkeypatch.setattr(match.driver, "compute_torques", flaky)
    events = match.tick()
    assert any(isinstance(e, RallyVoidedEvent) and "injected" in e.reason for e in events)
    _run(match, 3.0)
    voided_at = events[-1].time
    assert any(isinstance(e, ServeEvent) and e.time > voided_at for e in match.events)
    assert any(isinstance(e, TouchEvent) and e.time > voided_at for e in match.events)


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_a_non_finite_control_target_never_becomes_a_limit_torque_and_play_goes_on(
    monkeypatch, bad
):
    match = Match(MatchConfig(seed=2))
    _run(match, 1.0)
    limits = np.asarray(match.cfg.arena.torque_limits)
    tracker = match.driver.tracker
    real, real_ref = tracker.update_targets, tracker.update_reference
    sent: list[np.ndarray] = []

    def poisoned(plans, t, targets):  # The operational-space law's input.
        real(plans, t, targets)
        if 1.05 <= t < 1.06:  # Ten substeps with a corrupt target for arm 1.
            targets.pos[1, 0] = bad

    def poisoned_ref(plans, t):  # The computed-torque law's input.
        real_ref(plans, t)
        if 1.05 <= t < 1.06:
            tracker.reference[2, 1, 0] = bad

    real_step2 = mujoco.mj_step2

    def record_step2(m, d):
        sent.append(d.ctrl[match.physics.act_idx].copy())
        real_step2(m, d)

    monkeypatch.setattr(tracker, "update_targets", poisoned)
    monkeypatch.setattr(tracker, "update_reference", poisoned_ref)
    monkeypatch.setattr(mujoco, "mj_step2", record_step2)
    events = []
    while match.time < 1.2:
        events.extend(match.tick())
    voided = [e for e in events if isinstance(e, RallyVoidedEvent)]
    assert voided and "non-finite" in voided[0].reason
    sent_arr = np.array(sent)
    assert np.isfinite(sent_arr).all()
    assert not (np.abs(sent_arr[:, 1]) >= limits - 1e-9).any(), "a limit torque was sent"
    monkeypatch.undo()
    _run(match, 4.0)
    voided_at = voided[0].time
    assert any(isinstance(e, ServeEvent) and e.time > voided_at for e in match.events)
    assert any(isinstance(e, TouchEvent) and e.time > voided_at for e in match.events)


def test_games_follow_each_other_and_the_match_ends_after_the_last():
    match = Match(MatchConfig(seed=6, games=2, params=MatchParams(points_to_win=1)))
    while not match.finished and match.time < 120.0:
        match.tick()
    assert match.finished and len(match.scores) == 2
    overs = [e for e in match.events if isinstance(e, GameOverEvent)]
    assert [tuple(o.score) for o in overs] == list(match.scores)
    for score in match.scores:  # Each to 1 point but won by 2: 2-0 or 0-2... or longer.
        assert max(score) >= 2 and abs(score[0] - score[1]) == 2
    first_of_game2 = next(
        e for e in match.events if isinstance(e, PointEvent) and e.time > overs[0].time
    )
    assert sum(first_of_game2.score) == 1  # The second game starts at 0-0.
    assert match.game == 2
    ticks = match.tick_count
    assert match.tick() == [] and match.tick_count == ticks  # Nothing more happens.
