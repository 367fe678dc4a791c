"""The referee: every rule, table-driven, plus properties over random contact sequences."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim.constants import ROBOT_TEAM, Team, other_team
from sim.contacts import ContactEvent
from sim.events import ContactKind, Event
from sim.referee import begin_serve, build_referee, update_referee, void_rally
from sim.referee_state import Phase, RefereeConfig, RefereeState

NET, RIM, PADDLE, ROBOT, GROUND = (
    ContactKind.NET,
    ContactKind.RIM,
    ContactKind.PADDLE,
    ContactKind.ROBOT,
    ContactKind.GROUND,
)
CENTRE = (0.0, 0.0, 0.25)
EDGE = (0.42, 0.0, 0.25)
_DEFAULTS = RefereeConfig()
TIMEOUT = _DEFAULTS.possession_timeout
ROLL = _DEFAULTS.roll_time
WINDOW = _DEFAULTS.pocket_window


def ev(t, kind, robot=None, begin=True, pos=CENTRE) -> ContactEvent:
    return ContactEvent(time=t, kind=kind, robot=robot, begin=begin, pos=pos)


def bounce(t, kind, robot=None, pos=CENTRE, duration=0.012):
    """A contact that begins at `t` and ends `duration` later."""
    return [ev(t, kind, robot, True, pos), ev(t + duration, kind, robot, False, pos)]


def play(state: RefereeState, script) -> tuple[RefereeState, list[Event]]:
    """Feed `script` to the referee and collect its game events.

    Items: 'serve' tosses the ball, a list of contact events is applied up to its last time, and a
    number lets time pass until then with no contact.
    """
    out: list[Event] = []
    now = 0.0
    for item in script:
        if isinstance(item, str):
            assert item == "serve"
            state, events = begin_serve(state, now)
        elif isinstance(item, (int, float)):
            now = float(item)
            state, events = update_referee(state, [], now)
        else:
            now = max([now, *(e.time for e in item)])
            state, events = update_referee(state, item, now)
        out.extend(events)
    return state, out


def types(events, kind) -> list[dict]:
    """The JSON form of the events of type `kind`."""
    return [e.to_dict() for e in events if e.type == kind]


def faults(events) -> list[tuple[str, str]]:
    """(team, reason) of each fault."""
    return [(f["team"], f["reason"]) for f in types(events, "fault")]


def rim_inside_net(t):
    """A 60 ms net contact from `t` (not a roll), with the ball sagging into the rim near its end,
    later than `pocket_window` after the net contact began."""
    return [
        ev(t, NET),
        ev(t + 0.045, RIM),
        ev(t + 0.05, RIM, begin=False),
        ev(t + 0.06, NET, begin=False),
    ]


def strike(server=0, t=0.1):
    """The server hitting its toss."""
    return bounce(t, PADDLE, server)


GOOD_SERVE = ["serve", strike(), bounce(0.3, NET)]  # Robot 0 serves to robot 2; net ends at 0.312.
SERVE_NET_END = 0.312
FIELDED = [*GOOD_SERVE, bounce(0.6, PADDLE, 2)]  # Robot 2 fields the serve...
RETURNED = [*FIELDED, bounce(0.9, NET)]  # ... and returns it onto the net (ends at 0.912).
RETURN_NET_END = 0.912


# Serve.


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


@pytest.mark.parametrize(
    "attempt",
    [
        pytest.param(
            [strike(), bounce(0.11, ROBOT, 0), bounce(0.3, NET)], id="paddle+link-one-strike"
        ),
        pytest.param([strike(), bounce(0.3, NET, pos=(0.3, 0.2, 0.25))], id="inside-pocket-radius"),
        pytest.param([strike(), TIMEOUT - 0.01, bounce(TIMEOUT - 0.01, NET)], id="just-in-time"),
    ],
)
def test_legal_serve_is_in_play_for_the_receiver(attempt):
    state, events = play(build_referee(), ["serve", *attempt])
    assert not faults(events) and len(types(events, "touch")) == 1
    assert state.phase is Phase.RALLY and state.possession is Team.BLUE and state.serve_in_play


# (server, what follows the toss, reason): the serve must be struck once by the server alone and
# land on the net clear of the rim, within the possession timeout.
SERVICE_FAULTS = [
    pytest.param(0, [strike(), bounce(0.3, RIM)], "serve_rim", id="rim"),
    pytest.param(0, [strike(), bounce(0.3, NET, pos=EDGE)], "serve_pocket", id="pocket-radius"),
    pytest.param(
        0, [strike(), bounce(0.3, NET), bounce(0.32, RIM)], "serve_pocket", id="pocket-rim"
    ),
    pytest.param(
        0, [strike(), rim_inside_net(0.3)], "serve_pocket", id="pocket-rim-in-net-contact"
    ),
    pytest.param(0, [strike(), [ev(0.5, GROUND)]], "serve_missed_net", id="missed-net"),
    pytest.param(0, [strike(), bounce(0.3, PADDLE, 0)], "serve_double_touch", id="struck-twice"),
    pytest.param(
        2, [strike(2), bounce(0.3, ROBOT, 2)], "serve_double_touch", id="struck-then-link-touch"
    ),
    pytest.param(0, [bounce(0.1, PADDLE, 2)], "serve_touched_by_other", id="toss-by-receiver"),
    pytest.param(0, [bounce(0.1, ROBOT, 3)], "serve_touched_by_other", id="toss-by-partner-link"),
    pytest.param(1, [bounce(0.1, PADDLE, 0)], "serve_touched_by_other", id="toss-1-by-0"),
    pytest.param(
        0, [strike(), bounce(0.2, PADDLE, 2)], "serve_touched_by_other", id="flight-by-receiver"
    ),
    pytest.param(
        0, [strike(), bounce(0.2, PADDLE, 3)], "serve_touched_by_other", id="flight-by-partner"
    ),
    pytest.param(
        3,
        [strike(3), bounce(0.12, PADDLE, 2)],
        "serve_touched_by_other",
        id="flight-by-other-within-touch-window",
    ),
    pytest.param(0, [[ev(0.4, GROUND)]], "toss_dropped", id="toss-dropped-on-ground"),
    pytest.param(0, [bounce(0.4, NET)], "toss_dropped", id="toss-dropped-on-net"),
    pytest.param(0, [bounce(0.4, NET, pos=EDGE)], "toss_dropped", id="toss-dropped-on-net-edge"),
    pytest.param(0, [bounce(0.4, RIM)], "toss_dropped", id="toss-dropped-on-rim"),
    pytest.param(0, [TIMEOUT + 0.01], "serve_timeout", id="toss-never-struck"),
    pytest.param(1, [strike(1), TIMEOUT + 0.01], "serve_timeout", id="struck-never-reaching-net"),
]


@pytest.mark.parametrize(("server", "attempt", "reason"), SERVICE_FAULTS)
def test_service_fault_gives_a_second_attempt_then_the_point_to_the_receivers(
    server, attempt, reason
):
    serving = ROBOT_TEAM[server].value
    script = ["serve", *attempt]
    state, events = play(build_referee(first_server=server), script)
    assert [(f["team"], f["reason"], f["attempt"]) for f in types(events, "fault")] == [
        (serving, reason, 1)
    ]
    assert not types(events, "point")
    assert state.phase is Phase.DEAD_BALL and state.attempt == 2 and state.score == (0, 0)
    assert state.server == server
    state, events = play(state, script)
    assert types(events, "serve")[0]["attempt"] == 2
    assert [(f["team"], f["reason"], f["attempt"]) for f in types(events, "fault")] == [
        (serving, reason, 2)
    ]
    (point,) = types(events, "point")
    assert (point["team"], point["reason"]) == (other_team(ROBOT_TEAM[server]).value, reason)
    assert state.phase is Phase.DEAD_BALL and state.attempt == 1 and sum(state.score) == 1


@pytest.mark.parametrize("struck", [False, True], ids=["never-struck", "struck"])
def test_serve_timeout_counts_from_the_toss(struck):
    toss = 10.0
    script = [toss, "serve", *([strike(t=toss + 0.1)] if struck else []), toss + TIMEOUT - 0.01]
    state, events = play(build_referee(), script)
    assert not faults(events)
    assert state.phase is (Phase.SERVE_FLIGHT if struck else Phase.SERVE_TOSS)
    state, events = update_referee(state, [], toss + TIMEOUT + 0.01)
    assert [(f["reason"], f["time"]) for f in types(events, "fault")] == [
        ("serve_timeout", toss + TIMEOUT + 0.01)
    ]


# Serve reception: the receiver, diagonally across from the server, alone may field the serve.


@pytest.mark.parametrize(
    ("server", "fielders", "fault"),
    [
        pytest.param(0, [1], ("blue", "serve_fielded_by_partner"), id="serve-0-fielded-by-1"),
        pytest.param(1, [0], ("red", "serve_fielded_by_partner"), id="serve-1-fielded-by-0"),
        pytest.param(2, [3], ("red", "serve_fielded_by_partner"), id="serve-2-fielded-by-3"),
        pytest.param(3, [2], ("blue", "serve_fielded_by_partner"), id="serve-3-fielded-by-2"),
        pytest.param(0, [2, 1], None, id="serve-0-fielded-by-2-then-1"),
        pytest.param(1, [3, 0], None, id="serve-1-fielded-by-3-then-0"),
        pytest.param(3, [1, 2], None, id="serve-3-fielded-by-1-then-2"),
    ],
)
def test_only_the_receiver_may_field_the_serve_then_the_partner_may_play(server, fielders, fault):
    script = ["serve", strike(server), bounce(0.3, NET)]
    script += [bounce(0.6 + 0.3 * i, PADDLE, robot) for i, robot in enumerate(fielders)]
    state, events = play(build_referee(first_server=server), script)
    assert faults(events) == ([fault] if fault else [])
    if fault:
        (point,) = types(events, "point")
        assert point["team"] == ROBOT_TEAM[server].value and state.phase is Phase.DEAD_BALL
    else:
        assert state.phase is Phase.RALLY and state.touches == len(fielders)
        assert not state.serve_in_play


# Rally.


def test_ground_after_a_return_scores_for_the_returning_team():
    script = [*RETURNED, [ev(1.5, GROUND)]]
    state, events = play(build_referee(), script)
    (point,) = types(events, "point")
    assert point["team"] == "blue" and point["reason"] == "ground" and point["score"] == [0, 1]
    assert types(events, "fault")[0]["team"] == "red"
    assert state.phase is Phase.DEAD_BALL


@pytest.mark.parametrize(
    ("rally", "loser", "reason"),
    [
        ([bounce(0.6, PADDLE, 2), bounce(0.8, RIM)], "blue", "hit_rim"),
        ([bounce(0.6, PADDLE, 2), bounce(0.9, PADDLE, 2)], "blue", "same_robot_twice"),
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


# Net contacts: rolls, flickers and pockets. After the return onto the net (robot 2, blue) red has
# the ball; a roll or a fall-back is blue's fault.


@pytest.mark.parametrize(
    ("net", "fault_time"),
    [
        pytest.param([bounce(0.9, NET, duration=ROLL + 0.01)], 0.9 + ROLL + 0.01, id="at-its-end"),
        pytest.param([[ev(0.9, NET)], 0.9 + ROLL + 0.01], 0.9 + ROLL + 0.01, id="while-rolling"),
        pytest.param([[ev(0.9, NET)], 0.95, 1.2], 1.2, id="while-rolling-later"),
    ],
)
def test_net_contact_longer_than_roll_time_is_a_roll(net, fault_time):
    state, events = play(build_referee(), [*FIELDED, *net])
    assert [(f["team"], f["reason"], f["time"]) for f in types(events, "fault")] == [
        ("blue", "rolled_on_net", fault_time)
    ]
    assert types(events, "point")[0]["team"] == "red" and state.phase is Phase.DEAD_BALL


@pytest.mark.parametrize(
    "net",
    [
        pytest.param([bounce(0.9, NET, duration=0.015)], id="15-ms-bounce"),
        pytest.param(
            [[ev(0.9, NET)], 0.915, [ev(0.915, NET, begin=False)]], id="15-ms-bounce-ongoing"
        ),
        pytest.param([bounce(0.9, NET, duration=ROLL - 0.005)], id="just-under-roll-time"),
        pytest.param(
            [[ev(0.9, NET)], 0.9 + ROLL - 0.005, [ev(0.9 + ROLL - 0.005, NET, begin=False)]],
            id="just-under-roll-time-ongoing",
        ),
    ],
)
def test_net_bounce_shorter_than_roll_time_is_not_a_roll(net):
    state, events = play(build_referee(), [*FIELDED, *net, 1.1, bounce(1.2, PADDLE, 0)])
    assert not faults(events)
    assert state.phase is Phase.RALLY and state.possession is Team.RED and state.touches == 1


@pytest.mark.parametrize(
    ("script", "nets", "fault"),
    [
        pytest.param(
            [*GOOD_SERVE, bounce(SERVE_NET_END + WINDOW - 0.005, NET)], 1, None, id="serve-flicker"
        ),
        pytest.param(
            [*RETURNED, bounce(RETURN_NET_END + WINDOW - 0.005, NET)], 2, None, id="return-flicker"
        ),
        pytest.param(
            [*RETURNED, bounce(0.92, NET), bounce(0.94, NET), bounce(0.96, NET)],
            2,
            None,
            id="return-flickers-thrice",
        ),
        pytest.param(
            [*RETURNED, bounce(0.92, PADDLE, 0), bounce(0.935, NET)],
            3,
            None,
            id="touch-in-between-makes-a-new-bounce-even-within-window",
        ),
        pytest.param(
            [*GOOD_SERVE, bounce(SERVE_NET_END + WINDOW + 0.02, NET)],
            2,
            ("red", "fell_back_on_net"),
            id="serve-falls-back",
        ),
        pytest.param(
            [*RETURNED, bounce(RETURN_NET_END + WINDOW + 0.02, NET)],
            3,
            ("blue", "fell_back_on_net"),
            id="return-falls-back",
        ),
    ],
)
def test_second_net_contact_without_a_touch_is_the_same_bounce_only_within_the_pocket_window(
    script, nets, fault
):
    state, events = play(build_referee(), script)
    assert len(types(events, "net")) == nets
    assert faults(events) == ([fault] if fault else [])
    if fault is None:  # Each net event hands the ball over; the serve's gives it to blue.
        assert state.phase is Phase.RALLY and state.touches == 0
        assert state.possession is (Team.BLUE if nets % 2 else Team.RED)


@pytest.mark.parametrize(
    ("script", "fault"),
    [
        pytest.param(
            [*FIELDED, bounce(0.9, NET, pos=EDGE), bounce(0.915, RIM)], None, id="rally-pocket"
        ),
        pytest.param(
            [*FIELDED, bounce(0.9, NET, pos=EDGE), bounce(RETURN_NET_END + WINDOW - 0.005, RIM)],
            None,
            id="rally-pocket-late-in-window",
        ),
        pytest.param([*FIELDED, rim_inside_net(0.9)], None, id="rally-pocket-in-net-contact"),
        pytest.param(
            [*RETURNED, bounce(RETURN_NET_END + WINDOW + 0.02, RIM)],
            ("blue", "fell_back_on_rim"),
            id="rally-falls-back-on-rim",
        ),
        pytest.param(
            [*RETURNED, bounce(0.92, PADDLE, 0), bounce(0.935, RIM)],
            ("red", "hit_rim"),
            id="rally-touch-in-between-then-rim",
        ),
        pytest.param(
            [*GOOD_SERVE, bounce(SERVE_NET_END + WINDOW - 0.005, RIM)],
            ("red", "serve_pocket"),
            id="serve-pocket",
        ),
        pytest.param(
            [*GOOD_SERVE, bounce(SERVE_NET_END + WINDOW + 0.02, RIM)],
            ("red", "fell_back_on_rim"),
            id="serve-falls-back-on-rim",
        ),
    ],
)
def test_rim_right_after_the_net_is_a_pocket_legal_in_a_rally_but_not_on_a_serve(script, fault):
    state, events = play(build_referee(), [*script, bounce(1.3, PADDLE, 0)])
    assert len(types(events, "rim")) == 1
    assert faults(events) == ([fault] if fault else [])
    if fault is None:  # Red plays on.
        assert state.phase is Phase.RALLY and state.possession is Team.RED and state.touches == 1


def test_roll_whose_net_contact_flickers_is_still_a_roll():
    segments = [bounce(t, NET, duration=0.06) for t in (0.97, 1.04)]  # Gaps of 10 ms.
    state, events = play(build_referee(), [*FIELDED, bounce(0.9, NET, duration=0.06), *segments])
    assert len(types(events, "net")) == 2  # The return's 200 ms on the net are one contact...
    assert faults(events) == [("blue", "rolled_on_net")]  # ... and a roll.


# Serving rotation and scoring.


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


# (winner of the point, then server, receiver, score) from 0-0 with robot 0 serving, order
# (0, 1, 3, 2): a serving team's win hands the serve to the server's partner (towards the other
# receiver); a receiving team's win passes it to the next designated server in the order, counted
# from the designated server (not from the partner who served the last point).
ROTATION = [
    (Team.RED, 3, 1, (1, 0)),  # Robot 0 (designated) wins: partner 3.
    (Team.RED, 0, 2, (2, 0)),  # Robot 3 wins: back to 0.
    (Team.BLUE, 1, 3, (2, 1)),  # Receivers win: next after 0 is 1.
    (Team.BLUE, 2, 0, (2, 2)),  # Robot 1 wins: partner 2.
    (Team.RED, 3, 1, (3, 2)),  # Receivers win: next after 1 (not after 2) is 3.
    (Team.RED, 0, 2, (4, 2)),  # Robot 3 wins: partner 0.
    (Team.BLUE, 2, 0, (4, 3)),  # Receivers win: next after 3 (not after 0) is 2.
    (Team.BLUE, 1, 3, (4, 4)),  # Robot 2 wins: partner 1.
    (Team.BLUE, 2, 0, (4, 5)),  # Robot 1 wins: partner 2.
    (Team.RED, 0, 2, (5, 5)),  # Receivers win: next after 2 wraps around to 0.
]


def test_serving_rotation_follows_the_official_order_over_many_points():
    state = build_referee()
    for point, (winner, server, receiver, score) in enumerate(ROTATION, 1):
        state = _win_point(state, winner)
        assert (state.score, state.server, state.receiver) == (score, server, receiver), point
        _, (serve,) = begin_serve(state, 0.0)
        assert (serve.server, serve.receiver, serve.attempt) == (server, receiver, 1), point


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


# Phases and configuration.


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


# Properties.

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
