"""Typed events: one JSON form, read back exactly; frozen; bad JSON rejected naming the problem."""

from __future__ import annotations

import dataclasses
import json

import pytest
from hypothesis import given
from hypothesis import strategies as st

from sim.events import (
    EVENT_TYPES,
    Aim,
    AttemptEvent,
    FaultEvent,
    Intent,
    PointEvent,
    Team,
    TouchEvent,
    event_from_dict,
)

_finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
_vec = st.tuples(_finite, _finite, _finite)


def _values(cls):
    """A hypothesis strategy for instances of event class `cls`."""
    hints = {
        "time": _finite,
        "robot": st.integers(0, 3),
        "server": st.integers(0, 3),
        "receiver": st.integers(0, 3),
        "attempt": st.integers(1, 2),
        "touch": st.integers(1, 3),
        "team": st.sampled_from(Team),
        "winner": st.sampled_from(Team),
        "intent": st.sampled_from(Intent),
        "aim": st.sampled_from(Aim),
        "intercept": _vec,
        "target": _vec,
        "pos": _vec,
        "t_hit": _finite,
        "touched": st.booleans(),
        "success": st.booleans(),
        "reason": st.text(max_size=20),
        "name": st.sampled_from(["ball_speed", "gravity"]),
        "old": st.one_of(st.booleans(), _finite),
        "new": st.one_of(st.booleans(), _finite),
        "score": st.tuples(st.integers(0, 50), st.integers(0, 50)),
    }
    fields = {f.name: hints[f.name] for f in dataclasses.fields(cls)}
    optional = {"intent", "target", "attempt", "aim"} & {
        f.name for f in dataclasses.fields(cls) if f.default is None
    }
    for name in optional:
        fields[name] = st.one_of(st.none(), fields[name])
    return st.builds(cls, **fields)


@given(st.one_of(*(_values(cls) for cls in EVENT_TYPES.values())))
def test_every_event_survives_json_and_back(event):
    data = json.loads(json.dumps(event.to_dict()))
    assert data["type"] == event.type and list(data)[:2] == ["type", "time"]
    assert event_from_dict(data) == event


def test_json_form_keeps_the_documented_field_names_and_values():
    touch = TouchEvent(time=1.5, robot=2, team=Team.BLUE, touch=1)
    assert touch.to_dict() == {"type": "touch", "time": 1.5, "robot": 2, "team": "blue", "touch": 1}
    labelled = dataclasses.replace(touch, intent=Intent.PASS, target=(0.1, 0.2, 0.3))
    assert labelled.to_dict()["intent"] == "pass" and labelled.to_dict()["target"] == [
        0.1,
        0.2,
        0.3,
    ]
    attempt = AttemptEvent(time=0.5, robot=1, intent=Intent.SPIKE, intercept=(1.0, 2.0, 3.0),
                           t_hit=0.9, target=(0.0, 0.0, 0.2))  # fmt: skip
    assert list(attempt.to_dict()) == ["type", "time", "robot", "intent", "intercept", "t_hit",
                                       "target"]  # fmt: skip
    assert "attempt" not in FaultEvent(time=2.0, team=Team.RED, reason="ground").to_dict()
    point = PointEvent(time=3.0, team=Team.RED, reason="ground", score=(5, 4))
    assert point.to_dict()["score"] == [5, 4]


def test_events_cannot_be_changed_after_emission():
    touch = TouchEvent(time=1.5, robot=2, team=Team.BLUE, touch=1)
    with pytest.raises(dataclasses.FrozenInstanceError):
        touch.intent = Intent.SPIKE  # type: ignore[misc]


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"type": "teleport", "time": 1.0}, "unknown event type 'teleport'; valid: serve, attempt"),
        ({"type": "net", "time": 1.0, "pos": [0, 0, 0], "spin": 3}, "has no field(s) ['spin']"),
        ({"type": "net", "time": 1.0}, "event 'net'"),
        ({"type": "touch", "time": 1.0, "robot": 0, "team": "green", "touch": 1}, "green"),
    ],
)
def test_bad_json_is_rejected_naming_the_problem(data, message):
    with pytest.raises(ValueError, match=None) as info:
        event_from_dict(data)
    assert message in str(info.value)
