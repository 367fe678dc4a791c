"""The run summary, table-driven over hand-made event logs: every figure is what the log says."""

from __future__ import annotations

from server.summary import compute_summary
from sim.events import (
    AttemptEvent,
    AttemptResultEvent,
    GroundEvent,
    Intent,
    NetEvent,
    PointEvent,
    RallyVoidedEvent,
    ServeEvent,
    Team,
    TouchEvent,
)

TEAM = (Team.RED, Team.BLUE, Team.BLUE, Team.RED)
_P = (0.0, 0.0, 0.25)


def serve(t, attempt=1):
    return ServeEvent(time=t, server=0, receiver=2, attempt=attempt)


def go(t, robot, intent="spike"):
    return AttemptEvent(time=t, robot=robot, intent=Intent(intent), intercept=_P, t_hit=t + 0.3,
                        target=_P)  # fmt: skip


def hit(t, robot, n=1):
    return TouchEvent(time=t, robot=robot, team=TEAM[robot], touch=n)


def result(t, robot, ok, intent="spike"):
    return AttemptResultEvent(time=t, robot=robot, intent=Intent(intent), touched=True, success=ok)


def point(t, team, reason, score):
    return PointEvent(time=t, team=team, reason=reason, score=score)


LOG = [
    # Point 1: served, returned by robot 2, nobody sent after the return hit the net: ground.
    serve(0.5), go(0.5, 0, "serve"), hit(0.9, 0), NetEvent(time=1.2, pos=_P),
    result(1.2, 0, True, "serve"), go(1.2, 2), hit(1.6, 2), NetEvent(time=1.9, pos=_P),
    result(1.9, 2, True), GroundEvent(time=2.6, pos=(2.0, 0, 0.05)),
    point(2.6, Team.BLUE, "ground", (0, 1)),
    # Point 2: a fault on the first serve, then the second serve is an ace (one touch).
    serve(3.1), go(3.1, 1, "serve"), serve(3.8, attempt=2), go(3.8, 1, "serve"), hit(4.2, 1),
    NetEvent(time=4.5, pos=_P), result(4.5, 1, True, "serve"), go(4.5, 3), hit(4.9, 3),
    result(5.4, 3, False), GroundEvent(time=5.4, pos=(2, 0, 0.05)),
    point(5.4, Team.BLUE, "ground", (0, 2)),
    # A voided rally: its touches do not count toward a point.
    serve(6.0), go(6.0, 1, "serve"), hit(6.4, 1), RallyVoidedEvent(time=6.5, reason="diverged"),
    # Point 3: served, passed and spiked, then the opponents miss their attempt: rim.
    serve(7.0), go(7.0, 1, "serve"), hit(7.4, 1), NetEvent(time=7.7, pos=_P),
    result(7.7, 1, True, "serve"), go(7.7, 0, "pass"), hit(8.0, 0), go(8.0, 3), hit(8.4, 3, 2),
    result(8.4, 0, True, "pass"), NetEvent(time=8.7, pos=_P), result(8.7, 3, True),
    go(8.7, 1), hit(9.1, 1), result(9.4, 1, False), point(9.4, Team.RED, "hit_rim", (1, 2)),
]  # fmt: skip


def test_summary_counts_points_rallies_touches_and_hit_success_from_the_log():
    s = compute_summary(LOG, scores=[(1, 2)], sim_seconds=10.0, wall_seconds=4.0)
    assert s["scores"] == [[1, 2]]
    assert s["points"] == 3
    assert s["rallies"] == 4  # First serves: three points and the voided rally.
    assert s["touches"] == 2 + 2 + 1 + 4
    assert s["mean_touches_per_point"] == round(9 / 3, 3)
    assert s["attempts"] == 8 and s["hit_success_rate"] == round(6 / 8, 4)
    assert s["balls_not_attempted"] == 1  # Point 1: nobody went for the ball after the net.
    assert s["points_on_serve"] == 0 and s["points_on_return"] == 2  # Points 1 and 2.
    assert s["voided_rallies"] == 1
    assert s["point_reasons"] == {"ground": 2, "hit_rim": 1}
    assert list(s["point_reasons"]) == ["ground", "hit_rim"]  # Most frequent first.
    assert s["sim_seconds"] == 10.0 and s["wall_seconds"] == 4.0 and s["realtime_factor"] == 2.5


def test_an_ace_is_a_point_on_the_serve_and_an_empty_log_is_all_zero():
    ace = [serve(0.5), go(0.5, 0, "serve"), hit(0.9, 0), NetEvent(time=1.2, pos=_P),
           result(1.2, 0, True, "serve"), GroundEvent(time=2.0, pos=(2, 0, 0.05)),
           point(2.0, Team.RED, "ground", (1, 0))]  # fmt: skip
    s = compute_summary(ace, scores=[(1, 0)], sim_seconds=2.0, wall_seconds=0.0)
    assert s["points_on_serve"] == 1 and s["points_on_return"] == 0
    assert s["balls_not_attempted"] == 1 and s["realtime_factor"] == 0.0
    empty = compute_summary([], scores=[], sim_seconds=0.0, wall_seconds=1.0)
    assert empty["points"] == 0 and empty["mean_touches_per_point"] == 0.0
    assert empty["hit_success_rate"] == 0.0 and empty["point_reasons"] == {}
