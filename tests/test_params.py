"""Live match parameters: ranges, types, one change at a time."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from server.match import Match, MatchConfig
from sim.events import ParamChangeEvent
from sim.params import PARAM_RANGES, MatchParams, compute_param_change

_PARAMS = MatchParams(
    ball_speed=1.5, pass_probability=0.4, aim_noise=0.03, realtime_factor=2.0, points_to_win=11
)
"""Every field but `gravity` off its default, so a change that reset a field would show."""

_BAD_CHANGES = [
    ("ball_speed", 3.5, r"`ball_speed` must be in \[0.25, 3.0\], got 3.5"),
    ("ball_speed", float("nan"), "`ball_speed` must be a number"),
    ("pass_probability", -0.1, r"`pass_probability` must be in \[0.0, 1.0\]"),
    ("gravity", 1, "`gravity` must be true or false"),
    ("gravity", 0, "`gravity` must be true or false, got 0"),
    ("points_to_win", 2.5, r"`points_to_win` must be an integer in \[1, 99\]"),
    ("realtime_factor", "fast", "`realtime_factor` must be a number"),
    ("spin", 1.0, "unknown parameter 'spin'; valid: ball_speed"),
]


def test_defaults_are_valid_and_cover_every_parameter():
    params = MatchParams()
    assert set(PARAM_RANGES) == {f.name for f in params.__dataclass_fields__.values()}


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("ball_speed", 2.5),
        ("gravity", False),
        ("pass_probability", 0.0),
        ("realtime_factor", 1.0),
        ("points_to_win", 5),
    ],
)
def test_a_valid_change_sets_only_that_field(name, value):
    before = MatchParams()
    after = compute_param_change(before, name, value)
    assert getattr(after, name) == value
    for other in PARAM_RANGES:
        if other != name:
            assert getattr(after, other) == getattr(before, other)


@pytest.fixture(scope="module")
def live_match() -> Match:
    """A match 0.6 s in (its first serve is in the air), with `_PARAMS`."""
    match = Match(MatchConfig(seed=2, params=_PARAMS))
    while match.time < 0.6:
        match.tick()
    return match


@pytest.mark.parametrize(("name", "value", "message"), _BAD_CHANGES)
def test_a_bad_change_names_the_parameter_and_range_and_changes_nothing(
    live_match, name, value, message
):
    before = dataclasses.asdict(live_match.params)
    with pytest.raises(ValueError, match=message):
        compute_param_change(live_match.params, name, value)
    n_events = len(live_match.events)
    with pytest.raises(ValueError, match=message):
        live_match.set_param(name, value)
    for _ in range(3):  # A change is applied at the next tick: none may come.
        live_match.tick()
    assert dataclasses.asdict(live_match.params) == before
    assert live_match.physics.gravity_on == _PARAMS.gravity
    assert not [e for e in live_match.events[n_events:] if isinstance(e, ParamChangeEvent)]


def test_bad_changes_leave_a_live_match_on_the_course_of_its_twin():
    """Two matches of one seed; one is sent every bad change every 0.1 s through its serve and
    first touches. Both play the same events and end in the same state; then a valid change,
    for contrast, is applied at the next tick with its event."""
    cfg = MatchConfig(seed=2, params=_PARAMS)
    quiet, pestered = Match(cfg), Match(cfg)
    while quiet.time < 1.2:
        if pestered.tick_count % 100 == 0:
            for name, value, message in _BAD_CHANGES:
                with pytest.raises(ValueError, match=message):
                    pestered.set_param(name, value)
        quiet.tick()
        pestered.tick()
    assert len(quiet.events) >= 3  # Serve, attempts and touches happened meanwhile.
    assert [e.to_dict() for e in pestered.events] == [e.to_dict() for e in quiet.events]
    assert dataclasses.asdict(pestered.params) == dataclasses.asdict(_PARAMS)
    assert np.array_equal(pestered.physics.snapshot().state, quiet.physics.snapshot().state)
    pestered.set_param("ball_speed", 2.5)
    assert pestered.params.ball_speed == _PARAMS.ball_speed  # Not before the next tick.
    new_events = pestered.tick()
    assert pestered.params.ball_speed == 2.5
    changes = [e for e in new_events if isinstance(e, ParamChangeEvent)]
    assert [(e.name, e.old, e.new) for e in changes] == [("ball_speed", 1.5, 2.5)]


def test_construction_validates_too():
    with pytest.raises(ValueError, match="aim_noise"):
        MatchParams(aim_noise=1.0)
