"""The referee: every rule, table-driven, plus properties over random contact sequences."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim.constants import Team
from sim.contacts import ContactEvent
from sim.events import ContactKind, Event
from sim.referee import (
    Phase,
    RefereeConfig,
    RefereeState,
    begin_serve,
    build_referee,
    update_referee,
    void_rally,
)

NET, RIM, PADDLE, ROBOT, GROUND = (
    ContactKind.NET,
    ContactKind.RIM,
    ContactKind.PADDLE,
    ContactKind.ROBOT,
    ContactKind.GROUND,
)
CENTRE = (0.0, 0.0, 0.25)
EDGE = (0.42, 0.0, 0.25)


def ev(t, kind, robot=None, begin=True, pos=CENTRE) -> ContactEvent:
    return ContactEvent(time=t, kind=kind, robot=robot, begin=begin, pos=pos)


def bounce(t, kind, robot=None, pos=CENTRE, duration=0.012):
    """A contact that begins at `t` and ends `duration` later."""
    return [ev(t, kind, robot, True, pos), ev(t + duration, kind, robot, False, pos)]


def play(state: RefereeState, script) -> tuple[RefereeState, list[Event]]:
    """Feed `script` (lists of events, or 'serve' to toss) to the referee; collect game events."""
    out: list[Event] = []
    now = 0.0
    for item in script:
        if item == "serve":
            state, events = begin_serve(state, now)
        else:
            now = max([now, *(e.time for e in item)])
            state, events = update_referee(state, item, now)
        out.extend(events)
    return state, out


def types(events, kind) -> list[dict]:
    """The JSON form of the events of type `kind`."""
    return [e.to_dict() for e in events if e.type == kind]


GOOD_SERVE = ["serve", bounce(0.1, PADDLE, 0), bounce(0.3, NET)]  # Robot 0 serves to robot 2.


def test_good_serve_puts_ball_in_play_with_the_receiving_team():
    state, events = play(build_referee(), GOOD_SERVE)
    assert state.phase is Phase.RALLY and state.possession is Team.BLUE
    assert types(events, "serve")[0] == {
        "type": "serve",
        "time": 0.0,
        "server": 0,
        "receiver": 2,
        "attempt": 1,
    }
    assert types(events, "touch")[0]["robot"] == 0


def test_ground_after_a_return_scores_for_the_returning_team():
    script = [*GOOD_SERVE, bounce(0.6, PADDLE, 2), bounce(0.9, NET), [ev(1.5, GROUND)]]
    state, events = play(build_referee(), script)
    (point,) = types(events, "point")
    assert point["team"] == "blue" and point["reason"] == "ground" and point["score"] == [0, 1]
    assert types(events, "fault")[0]["team"] == "red"
    assert state.phase is Phase.DEAD_BALL


@pytest.mark.parametrize(
    ("serve_contacts", "reason"),
    [
        ([bounce(0.3, RIM)], "serve_rim"),
        ([bounce(0.3, NET, pos=EDGE)], "serve_pocket"),
        ([bounce(0.3, NET), bounce(0.32, RIM)], "serve_pocket"),
        ([[ev(0.5, GROUND)]], "serve_missed_net"),
        ([bounce(0.3, PADDLE, 0)], "serve_double_touch"),
    ],
)
def test_service_fault_gives_a_second_attempt_then_the_point(serve_contacts, reason):
    faulty = ["serve", bounce(0.1, PADDLE, 0), *serve_contacts]
    state, events = play(build_referee(), faulty)
    assert state.phase is Phase.DEAD_BALL and state.attempt == 2 and state.score == (0, 0)
    assert types(events, "fault")[0]["reason"] == reason
    state, events = play(state, faulty)
    assert state.score == (0, 1)
    assert types(events, "serve")[0]["attempt"] == 2
    assert types(events, "point")[0]["reason"] == reason


def test_dropped_toss_is_a_service_fault():
    state, events = play(build_referee(), ["serve", [ev(0.4, GROUND)]])
    assert types(events, "fault")[0]["reason"] == "toss_dropped" and state.attempt == 2


@pytest.mark.parametrize(
    ("rally", "loser", "reason"),
    [
        ([bounce(0.6, PADDLE, 2), bounce(0.8, RIM)], "blue", "hit_rim"),
        ([bounce(0.6, PADDLE, 2), bounce(0.9, PADDLE, 2)], "blue", "same_robot_twice"),
        ([bounce(0.6, PADDLE, 1)], "blue", "serve_fielded_by_partner"),
        ([bounce(0.6, PADDLE, 3)], "red", "touch_out_of_turn"),
        (
            [
                bounce(0.6, PADDLE, 2),
                bounce(0.9, PADDLE, 1),
                bounce(1.2, PADDLE, 2),
                bounce(1.5, PADDLE, 1),
            ],
            "blue",
            "too_many_touches",
        ),
        ([bounce(0.6, PADDLE, 2), bounce(0.9, NET), bounce(1.3, NET)], "blue", "fell_back_on_net"),
        ([bounce(0.6, PADDLE, 2), bounce(0.9, NET), bounce(1.2, RIM)], "blue", "fell_back_on_rim"),
        ([bounce(0.6, PADDLE, 2), bounce(0.9, NET, duration=0.2)], "blue", "rolled_on_net"),
        ([bounce(0.6, PADDLE, 2), [ev(1.4, GROUND)]], "blue", "ground"),
        ([[ev(1.0, GROUND)]], "blue", "ground"),
    ],
)
def test_rally_fault_ends_the_point_against_the_faulting_team(rally, loser, reason):
    state, events = play(build_referee(), [*GOOD_SERVE, *rally])
    (fault,) = types(events, "fault")
    assert (fault["team"], fault["reason"]) == (loser, reason)
    (point,) = types(events, "point")
    assert point["team"] != loser
    assert state.phase is Phase.DEAD_BALL


def test_pocket_during_a_rally_is_legal():
    rally = [
        bounce(0.6, PADDLE, 2),
        bounce(0.9, NET, pos=EDGE),
        bounce(0.915, RIM),
        bounce(1.3, PADDLE, 0),
    ]
    state, events = play(build_referee(), [*GOOD_SERVE, *rally])
    assert not types(events, "fault")
    assert state.phase is Phase.RALLY and state.possession is Team.RED and state.touches == 1


def test_three_touches_then_the_net_are_legal_and_flip_possession():
    rally = [
        bounce(0.6, PADDLE, 2),
        bounce(0.9, PADDLE, 1),
        bounce(1.2, PADDLE, 2),
        bounce(1.5, NET),
    ]
    state, events = play(build_referee(), [*GOOD_SERVE, *rally])
    assert not types(events, "fault")
    assert [t["touch"] for t in types(events, "touch")] == [1, 1, 2, 3]
    assert state.possession is Team.RED and state.touches == 0


def test_paddle_and_link_contacts_of_one_robot_at_once_are_one_touch():
    rally = [bounce(0.6, PADDLE, 2), bounce(0.61, ROBOT, 2), bounce(0.9, NET)]
    state, events = play(build_referee(), [*GOOD_SERVE, *rally])
    assert not types(events, "fault") and len(types(events, "touch")) == 2


def test_a_rally_stuck_off_the_net_times_out():
    state, events = play(build_referee(), [*GOOD_SERVE, bounce(0.6, PADDLE, 2)])
    state, events = update_referee(state, [], 0.6 + 7.0)
    assert types(events, "fault")[0]["reason"] == "possession_timeout"


def _win_point(state: RefereeState, winner: Team) -> RefereeState:
    """Serve and let the ground end it for `winner` (via the serve itself or the return)."""
    state, _ = begin_serve(state, 0.0)
    s, r = state.server, state.receiver
    if state.serving_team is winner:  # Ace: the receiving team lets it drop.
        script = [bounce(0.1, PADDLE, s), bounce(0.3, NET), [ev(1.0, GROUND)]]
    else:  # The receiver returns it and the serving team lets it drop.
        script = [
            bounce(0.1, PADDLE, s),
            bounce(0.3, NET),
            bounce(0.6, PADDLE, r),
            bounce(0.9, NET),
            [ev(1.5, GROUND)],
        ]
    for item in script:
        state, _ = update_referee(state, item, item[-1].time)
    return state


def test_serving_team_winning_passes_the_serve_to_the_partner_towards_the_other_receiver():
    state = _win_point(build_referee(), Team.RED)
    assert state.score == (1, 0) and state.server == 3 and state.receiver == 1


def test_receiving_team_winning_passes_the_serve_to_the_next_in_order():
    state = _win_point(build_referee(), Team.BLUE)
    assert state.score == (0, 1) and state.server == 1 and state.receiver == 3
    state = _win_point(state, Team.RED)
    assert state.server == 3  # Next after robot 1 in the order (0, 1, 3, 2).
    state = _win_point(state, Team.BLUE)
    assert state.server == 2


def test_game_goes_on_at_21_20_and_ends_at_22_20():
    state = build_referee(RefereeConfig(points_to_win=21, win_by=2))
    for _ in range(20):
        state = _win_point(state, Team.RED)
        state = _win_point(state, Team.BLUE)
    state = _win_point(state, Team.RED)
    assert state.score == (21, 20) and state.phase is Phase.DEAD_BALL
    state = _win_point(state, Team.RED)
    assert state.score == (22, 20) and state.phase is Phase.GAME_OVER and state.winner is Team.RED


def test_short_game_ends_at_points_to_win():
    state = build_referee(RefereeConfig(points_to_win=3))
    for _ in range(3):
        state = _win_point(state, Team.BLUE)
    assert state.phase is Phase.GAME_OVER and state.winner is Team.BLUE


def test_dead_ball_ignores_contacts_and_void_replays_the_serve():
    state, _ = play(build_referee(), [*GOOD_SERVE, bounce(0.6, PADDLE, 2)])
    voided = void_rally(state)
    assert voided.phase is Phase.DEAD_BALL and voided.server == 0 and voided.score == (0, 0)
    after, events = update_referee(voided, bounce(1.0, GROUND), 1.0)
    assert after == voided and events == []


def test_begin_serve_outside_a_dead_ball_is_rejected():
    state, _ = play(build_referee(), GOOD_SERVE)
    with pytest.raises(ValueError, match="dead ball"):
        begin_serve(state, 1.0)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"points_to_win": 0}, "points_to_win"),
        ({"win_by": 0}, "win_by"),
        ({"serve_order": (0, 3, 1, 2)}, "serve_order"),
    ],
)
def test_referee_config_rejects_bad_values_naming_them(kwargs, field):
    with pytest.raises(ValueError, match=field):
        RefereeConfig(**kwargs)


_contact = st.tuples(
    st.floats(0.001, 0.4),
    st.sampled_from([NET, RIM, PADDLE, ROBOT, GROUND]),
    st.integers(0, 3),
    st.booleans(),
    st.sampled_from([CENTRE, EDGE]),
)


@settings(max_examples=300, deadline=None)
@given(st.lists(_contact, min_size=1, max_size=120), st.integers(1, 7))
def test_random_contact_sequences_keep_the_score_and_touch_invariants(contacts, points_to_win):
    state = build_referee(RefereeConfig(points_to_win=points_to_win, win_by=1))
    now = 0.0
    for gap, kind, robot, begin, pos in contacts:
        if state.phase is Phase.DEAD_BALL:
            state, _ = begin_serve(state, now)
        now += gap
        robot_or_none = robot if kind in (PADDLE, ROBOT) else None
        before = state
        state, events = update_referee(state, [ev(now, kind, robot_or_none, begin, pos)], now)
        points = types(events, "point")
        gained = [a - b for a, b in zip(state.score, before.score)]
        assert all(g >= 0 for g in gained)  # Scores never decrease.
        assert sum(gained) == len(points) <= 1  # Exactly one team scores per finished rally.
        if points:
            winner = 0 if points[0]["team"] == "red" else 1
            assert gained[winner] == 1 and list(state.score) == points[0]["score"]
        assert state.touches <= state.cfg.max_touches
        for touch in types(events, "touch"):
            assert 1 <= touch["touch"] <= state.cfg.max_touches
        if before.phase is Phase.GAME_OVER:
            assert state == before and not events
        assert max(state.score) <= points_to_win
