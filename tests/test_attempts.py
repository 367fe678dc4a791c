"""Hit-success bookkeeping, table-driven over hand-made event sequences (no physics)."""

from __future__ import annotations

import pytest

from server.attempts import AttemptLog
from sim.events import (
    AttemptEvent,
    AttemptResultEvent,
    GroundEvent,
    Intent,
    NetEvent,
    RimEvent,
    Team,
    TouchEvent,
)

RIM_INNER = 0.442
ON_NET = (0.1, 0.0, 0.25)
OUTSIDE = (0.45, 0.0, 0.25)
TEAM = (Team.RED, Team.BLUE, Team.BLUE, Team.RED)


def attempt(t, robot, intent, target=(0.0, 0.0, 0.25)) -> AttemptEvent:
    return AttemptEvent(time=t, robot=robot, intent=Intent(intent), intercept=(0.5, 0.5, 0.5),
                        t_hit=t + 0.4, target=target)  # fmt: skip


def touch(t, robot, n=1) -> TouchEvent:
    return TouchEvent(time=t, robot=robot, team=TEAM[robot], touch=n)


def run(script, rally_over_at=None):
    """Feed `script` (('start', [attempts]) or ('contacts', [events])) to a log; the emitted events."""
    log = AttemptLog(rim_inner=RIM_INNER)
    out = []
    for kind, items in script:
        if kind == "start":
            log.update_started(items)
        else:
            out.extend(log.update(items, items[-1].time))
    if rally_over_at is not None:
        out.extend(log.update_rally_over(rally_over_at))
    return log, out


def results(events):
    return [(e.robot, e.intent.value, e.touched, e.success) for e in events
            if isinstance(e, AttemptResultEvent)]  # fmt: skip


@pytest.mark.parametrize(
    ("script", "expected"),
    [
        # A spike touched, then the net inside the rim: success.
        ([("start", [attempt(0, 1, "spike")]), ("contacts", [touch(0.4, 1)]),
          ("contacts", [NetEvent(time=0.7, pos=ON_NET)])], [(1, "spike", True, True)]),
        # A spike onto the net but outside the rim's inner edge: failure.
        ([("start", [attempt(0, 1, "spike")]), ("contacts", [touch(0.4, 1)]),
          ("contacts", [NetEvent(time=0.7, pos=OUTSIDE)])], [(1, "spike", True, False)]),
        # A serve straight into the rim: failure.
        ([("start", [attempt(0, 0, "serve")]), ("contacts", [touch(0.4, 0)]),
          ("contacts", [RimEvent(time=0.7, pos=OUTSIDE)])], [(0, "serve", True, False)]),
        # A pass reaching the partner (robot 3 for robot 0): success.
        ([("start", [attempt(0, 0, "pass")]), ("contacts", [touch(0.4, 0)]),
          ("contacts", [touch(0.9, 3, 2)])], [(0, "pass", True, True)]),
        # A pass whose next contact is the net: failure (it was meant for the partner).
        ([("start", [attempt(0, 0, "pass")]), ("contacts", [touch(0.4, 0)]),
          ("contacts", [NetEvent(time=0.9, pos=ON_NET)])], [(0, "pass", True, False)]),
        # A spike whose next contact is the ground: failure.
        ([("start", [attempt(0, 2, "spike")]), ("contacts", [touch(0.4, 2)]),
          ("contacts", [GroundEvent(time=0.9, pos=(2.0, 0.0, 0.05))])], [(2, "spike", True, False)]),
    ],
)  # fmt: skip
def test_an_attempt_succeeds_only_when_its_next_contact_is_what_its_intent_planned(
    script, expected
):
    log, out = run(script)
    assert results(out) == expected
    assert log.open == ()


def test_a_touch_is_labelled_with_its_attempts_intent_and_target_and_never_changed():
    first = touch(0.4, 1)
    log, out = run([("start", [attempt(0, 1, "spike", target=(0.1, 0.2, 0.25))]),
                    ("contacts", [first])])  # fmt: skip
    assert out == [TouchEvent(time=0.4, robot=1, team=Team.BLUE, touch=1, intent=Intent.SPIKE,
                              target=(0.1, 0.2, 0.25))]  # fmt: skip
    assert first.intent is None  # The referee's event itself is not modified.
    assert log.open[0].touched


def test_a_touch_by_a_robot_nobody_sent_is_not_labelled():
    _, out = run([("start", [attempt(0, 1, "spike")]), ("contacts", [touch(0.4, 2)])])
    assert out == [touch(0.4, 2)]


def test_a_replan_supersedes_the_untouched_attempt_but_keeps_the_touched_one():
    log, out = run(
        [
            ("start", [attempt(0.0, 0, "pass")]),
            ("contacts", [touch(0.4, 0)]),
            ("start", [attempt(0.45, 3, "spike")]),  # The partner is sent.
            ("start", [attempt(0.5, 3, "spike")]),  # Re-planned: the first spike plan goes.
        ]
    )
    assert [(a.attempt.robot, a.attempt.time, a.touched) for a in log.open] == [
        (0, 0.0, True),
        (3, 0.5, False),
    ]
    assert results(out) == []


def test_when_the_rally_ends_every_open_attempt_fails_touched_or_not():
    log, out = run(
        [("start", [attempt(0.0, 0, "pass")]), ("contacts", [touch(0.4, 0)]),
         ("start", [attempt(0.45, 3, "spike")])],
        rally_over_at=1.2,
    )  # fmt: skip
    assert results(out) == [(0, "pass", True, False), (3, "spike", False, False)]
    assert all(e.time == 1.2 for e in out if isinstance(e, AttemptResultEvent))
    assert log.open == ()


def test_results_follow_the_contacts_of_the_same_tick():
    _, out = run(
        [("start", [attempt(0, 1, "spike")]),
         ("contacts", [touch(0.4, 1), NetEvent(time=0.45, pos=ON_NET)])]
    )  # fmt: skip
    assert [e.type for e in out] == ["touch", "net", "attempt_result"]
    assert results(out) == [(1, "spike", True, True)]
