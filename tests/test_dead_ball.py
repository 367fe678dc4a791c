"""Dead balls without gravity: out of every allowed robot's reach, or out of the playing area."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from sim.config import ArenaConfig
from sim.constants import Team
from sim.dead_ball import build_play_area, compute_dead_ball
from sim.events import FaultEvent, PointEvent
from sim.referee import build_referee, update_referee
from sim.referee_state import Phase, RefereeConfig

AREA = build_play_area(ArenaConfig(), RefereeConfig())


def test_ball_flying_away_from_every_robot_is_unreachable():
    # Straight out between robots 0 and 3 (bases at (1, 1) and (1, -1)), well past their reach.
    assert compute_dead_ball(AREA, (1.9, 0.0, 0.5), (1.0, 0.0, 0.0), (0, 3)) == "unreachable"


def test_ball_heading_to_an_allowed_robot_or_to_the_set_is_alive():
    toward_robot0 = compute_dead_ball(AREA, (1.9, 0.0, 0.5), (-0.3, 0.3, 0.0), (0,))
    toward_set = compute_dead_ball(AREA, (1.5, 0.0, 0.5), (-1.0, 0.0, -0.2), ())
    assert toward_robot0 is None and toward_set is None


def test_only_the_robots_allowed_to_play_count():
    # Robot 0's shoulder is 0.5 m away, but only robot 1 (across) may play the ball.
    pos, vel = (1.0, 1.4, 0.4), (0.0, 1.0, 0.0)
    assert compute_dead_ball(AREA, pos, vel, (0,)) is None
    assert compute_dead_ball(AREA, pos, vel, (1,)) == "unreachable"


def test_ball_outside_the_playing_area_is_out_of_play_and_on_the_ground_is_left_to_the_ground():
    assert compute_dead_ball(AREA, (3.5, 0.0, 0.5), (0.0, 0.0, 0.0), (0, 1, 2, 3)) == "out_of_play"
    assert compute_dead_ball(AREA, (2.0, 2.0, 0.01), (1.0, 0.0, 0.0), ()) is None


def test_referee_ends_the_rally_at_once_on_a_dead_ball_and_the_team_to_play_it_loses():
    state = build_referee(first_server=0)
    state = replace(state, phase=Phase.RALLY, possession=Team.RED)
    still, events = update_referee(
        state, [], 1.0, dead_ball=(AREA, np.array([0.6, 0.6, 0.5]), np.zeros(3))
    )
    assert still.phase is Phase.RALLY and events == []
    over, events = update_referee(
        state, [], 1.0, dead_ball=(AREA, np.array([1.9, 0.0, 0.5]), np.array([1.0, 0.0, 0.0]))
    )
    assert over.phase is Phase.DEAD_BALL
    assert [type(e) for e in events] == [FaultEvent, PointEvent]
    assert events[0].team is Team.RED and events[1].team is Team.BLUE
    assert events[1].reason == "unreachable"
