"""Play figures over a hand-made event log: possessions, first-touch passes, feed returns."""

from __future__ import annotations

from server.play_figures import compute_play_figures
from server.summary import compute_summary
from sim.events import (
    Aim,
    AttemptEvent,
    AttemptResultEvent,
    FaultEvent,
    GroundEvent,
    Intent,
    NetEvent,
    PointEvent,
    ServeEvent,
    Team,
    TouchEvent,
)

TEAM = (Team.RED, Team.BLUE, Team.BLUE, Team.RED)
_P = (0.0, 0.0, 0.25)


def go(t, robot, intent, aim=None):
    return AttemptEvent(time=t, robot=robot, intent=Intent(intent), intercept=_P, t_hit=t + 0.3,
                        target=_P, aim=aim)  # fmt: skip


def hit(t, robot, n, intent):
    return TouchEvent(time=t, robot=robot, team=TEAM[robot], touch=n, intent=Intent(intent))


def result(t, robot, intent, ok=True):
    return AttemptResultEvent(time=t, robot=robot, intent=Intent(intent), touched=True, success=ok)


LOG = [
    # Served to robot 2, who passes to robot 1, who feeds robot 0; robot 0 returns it with a kill.
    ServeEvent(time=0.5, server=0, receiver=2, attempt=1), go(0.5, 0, "serve", Aim.FEED),
    hit(0.9, 0, 1, "serve"), go(0.9, 2, "pass"), NetEvent(time=1.2, pos=_P),
    result(1.2, 0, "serve"), hit(1.6, 2, 1, "pass"), go(1.6, 1, "spike", Aim.FEED),
    hit(2.0, 1, 2, "spike"), result(2.0, 2, "pass"), go(2.0, 0, "spike", Aim.KILL),
    NetEvent(time=2.3, pos=_P), result(2.3, 1, "spike"), hit(2.6, 0, 1, "spike"),
    NetEvent(time=2.9, pos=_P), result(2.9, 0, "spike"), GroundEvent(time=3.5, pos=(2, 0, 0.05)),
    FaultEvent(time=3.5, team=Team.BLUE, reason="ground"),
    PointEvent(time=3.5, team=Team.RED, reason="ground", score=(1, 0)),
    # A serve into the pocket: its net landing starts no possession.
    ServeEvent(time=4.0, server=0, receiver=2, attempt=1), go(4.0, 0, "serve", Aim.FEED),
    hit(4.4, 0, 1, "serve"), NetEvent(time=4.7, pos=(0.4, 0.0, 0.25)),
    FaultEvent(time=4.7, team=Team.RED, reason="serve_pocket", attempt=1),
]  # fmt: skip


def test_possessions_first_touch_passes_and_feed_returns_are_what_the_log_says():
    figures = compute_play_figures(LOG)
    assert figures["passes"] == 1
    assert figures["possessions"] == 3  # Blue after the serve, red after the feed, blue again.
    assert figures["possessions_touched"] == 2 and figures["first_touch_passes"] == 1
    assert figures["pass_share"] == 0.5
    assert figures["possessions_per_point"] == 4.0  # The serve's and three more, one point.
    assert figures["feeds_on_net"] == 1 and figures["feeds_returned"] == 1  # The kill is no feed.
    # From the toss at 0.5 s to the point at 3.5 s; the unfinished point after it does not count.
    assert figures["point_seconds"] == 3.0 and figures["mean_point_seconds"] == 3.0
    summary = compute_summary(LOG, scores=[(1, 0)], sim_seconds=5.0, wall_seconds=1.0)
    assert {k: summary[k] for k in figures} == figures
