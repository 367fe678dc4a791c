"""Live match parameters: ranges, types, one change at a time."""

from __future__ import annotations

import pytest

from sim.params import PARAM_RANGES, MatchParams, compute_param_change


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


@pytest.mark.parametrize(
    ("name", "value", "message"),
    [
        ("ball_speed", 3.5, r"`ball_speed` must be in \[0.25, 3.0\], got 3.5"),
        ("ball_speed", float("nan"), "`ball_speed` must be a number"),
        ("pass_probability", -0.1, r"`pass_probability` must be in \[0.0, 1.0\]"),
        ("gravity", 1, "`gravity` must be true or false"),
        ("points_to_win", 2.5, r"`points_to_win` must be an integer in \[1, 99\]"),
        ("realtime_factor", "fast", "`realtime_factor` must be a number"),
        ("spin", 1.0, "unknown parameter 'spin'; valid: ball_speed"),
    ],
)
def test_a_bad_change_names_the_parameter_and_range_and_changes_nothing(name, value, message):
    before = MatchParams()
    with pytest.raises(ValueError, match=message):
        compute_param_change(before, name, value)
    assert before == MatchParams()


def test_construction_validates_too():
    with pytest.raises(ValueError, match="aim_noise"):
        MatchParams(aim_noise=1.0)
