"""Rewind: a seek to any time in the history reproduces the match exactly as it was then.

"Exactly" is the whole match snapshot (physics bit for bit, referee, strategy with its plans, the
random generator, parameters, open attempts, events), compared as pickled bytes, and the live
parameter changes of the timeline, which the re-simulation applies again at their ticks.
"""

from __future__ import annotations

import pickle

import pytest

from server.match import Match, MatchConfig
from sim.events import ParamChangeEvent
from sim.params import MatchParams

CHANGES = {2345: ("ball_speed", 1.5), 4321: ("pass_probability", 1.0), 6003: ("aim_noise", 0.05)}
"""Parameter changes submitted before these ticks."""
TARGETS = (2222, 3507, 6003, 6004, 7777, 9001)
"""Ticks whose whole state is recorded while playing (none is a keyframe: those fall every 100)."""
END = 10_000


def _bytes(match: Match) -> bytes:
    return pickle.dumps((match.snapshot(), match.events, match.timeline.applied))


def _play_to(match: Match, tick: int, record: dict | None = None) -> None:
    while match.tick_count < tick:
        if match.tick_count in CHANGES and not (match.timeline.replaying or match.timeline.pending):
            match.set_param(*CHANGES[match.tick_count])
        match.tick()
        if record is not None and match.tick_count in TARGETS:
            record[match.tick_count] = _bytes(match)


@pytest.fixture(scope="module")
def recorded() -> tuple[Match, dict[int, bytes], bytes]:
    """A 10 s game with three live parameter changes, the state at each target tick, the end."""
    match = Match(MatchConfig(seed=21))
    states: dict[int, bytes] = {}
    _play_to(match, END, states)
    return match, states, _bytes(match)


def _time_of(tick: int) -> float:
    return tick * 0.001


def test_seek_between_keyframes_after_parameter_changes_is_the_recorded_state(recorded):
    match, states, end = recorded
    for tick in (9001, 7777, 6004, 3507):  # Each between keyframes; the future is replayed.
        match.seek(_time_of(tick))
        assert match.tick_count == tick
        assert _bytes(match) == states[tick], f"state differs after seeking to tick {tick}"
    _play_to(match, END)
    assert _bytes(match) == end


def test_seeking_twice_to_the_same_time_gives_the_same_state(recorded):
    match, states, end = recorded
    match.seek(_time_of(6003))
    first = _bytes(match)
    match.seek(_time_of(6003))
    assert _bytes(match) == first == states[6003]
    _play_to(match, END)
    assert _bytes(match) == end


def test_a_seek_to_the_moment_of_a_change_keeps_it_for_the_tick_from_there(recorded):
    match, states, end = recorded
    match.seek(_time_of(6003))  # The aim noise change is applied at the start of tick 6003.
    assert match.params.aim_noise == 0.02 and _bytes(match) == states[6003]
    events = match.tick()  # Nobody submits it again: the timeline has it.
    assert [(e.name, e.new) for e in events if isinstance(e, ParamChangeEvent)] == [
        ("aim_noise", 0.05)
    ]
    assert _bytes(match) == states[6004]
    _play_to(match, END)
    assert _bytes(match) == end


def test_seek_keeps_the_parameter_changes_and_their_events(recorded):
    match, _, end = recorded
    match.seek(_time_of(7000))
    changes = [(e.name, e.new) for e in match.events if isinstance(e, ParamChangeEvent)]
    assert changes == [("ball_speed", 1.5), ("pass_probability", 1.0), ("aim_noise", 0.05)]
    assert match.params.ball_speed == 1.5 and match.params.pass_probability == 1.0
    match.seek(_time_of(3000))  # Before the second change: it is not in force any more.
    assert (match.params.ball_speed, match.params.pass_probability) == (1.5, 0.6)
    _play_to(match, END)
    assert _bytes(match) == end


def test_a_change_submitted_just_before_a_seek_is_applied_after_it(recorded):
    match, _, end = recorded
    match.set_param("gravity", False)
    match.seek(_time_of(5000))
    assert match.params.gravity is True  # Not applied during the re-simulation.
    events = match.tick()
    assert [(e.name, e.new) for e in events if isinstance(e, ParamChangeEvent)] == [
        ("gravity", False)
    ]
    assert not match.physics.gravity_on
    match.seek(_time_of(4000))  # That change was after 4 s: it is gone with that future.
    assert match.params.gravity is True
    _play_to(match, END)
    assert _bytes(match) == end


def test_seek_across_points_and_games_restores_scores_and_server():
    match = Match(MatchConfig(seed=2, games=3, params=MatchParams(points_to_win=1)))
    states = {}
    while len(match.scores) < 2:
        match.tick()
        if match.tick_count % 997 == 0:
            states[match.tick_count] = _bytes(match)
    end_tick, end = match.tick_count, _bytes(match)
    assert len(states) >= 3
    for tick in sorted(states, reverse=True):
        match.seek(_time_of(tick))
        assert _bytes(match) == states[tick]
    while match.tick_count < end_tick:
        match.tick()
    assert _bytes(match) == end


def test_history_horizon_bounds_what_can_be_sought():
    match = Match(MatchConfig(seed=1, history_horizon=2.0, keyframe_interval=0.1))
    while match.time < 5.0:
        match.tick()
    lo, hi = match.history.span
    assert lo == pytest.approx(3.0, abs=0.11) and hi == pytest.approx(5.0, abs=0.11)
    with pytest.raises(ValueError, match="outside the recorded history"):
        match.seek(1.0)
    match.seek(3.5)
    assert match.time == pytest.approx(3.5, abs=1e-9)
