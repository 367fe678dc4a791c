"""The referee: official Spikeball rules as a pure function of its state and the contact events.

Rules enforced (official rules, rally scoring):

- "Possession changes when the ball contacts the net. Each team has up to 3 touches per
  possession"; the same robot may not touch twice in a row; any body part counts as a touch.
- "The rally ends and a point is awarded when: the ball contacts the ground or otherwise isn't
  returned onto the net within 3 touches; the ball is hit directly into the rim; the ball bounces
  and falls back onto the net or rim; the ball clearly rolls across the net." A pocket during a
  rally is legal.
- Serve: "the server stands 180 degrees across the designated receiver, the only player allowed
  to field the serve"; the serve must hit the net first; a rim or a pocket on the serve is a fault;
  two attempts. "If the receiving team wins the point, the next designated player serves according
  to the initial sequence. Otherwise, the server switches places with his/her partner and serves to
  the other receiving team member" (robots stay put, so the partner serves to the robot across).
- Games to `points_to_win`, won by `win_by`.
- Without gravity a ball nobody may reach any more, or out of the playing area, is not returned
  (`update_referee_dead_ball`, `sim.dead_ball`): the point ends at once.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

from sim.constants import (
    NUM_ROBOTS,
    ROBOT_TEAM,
    Team,
    check_robot,
    other_team,
    partner,
    team_robots,
)
from sim.contacts import ContactEvent
from sim.dead_ball import PlayArea, compute_dead_ball
from sim.events import (
    ContactKind,
    Event,
    FaultEvent,
    GameOverEvent,
    GroundEvent,
    NetEvent,
    PointEvent,
    RimEvent,
    ServeEvent,
    TouchEvent,
)
from sim.referee_state import Phase, RefereeConfig, RefereeState


def build_referee(
    cfg: RefereeConfig | None = None, *, first_server: int | None = None
) -> RefereeState:
    """A new game, 0-0, waiting for the first serve by `first_server` (default: first in order)."""
    cfg = cfg or RefereeConfig()
    server = cfg.serve_order[0] if first_server is None else check_robot(first_server)
    return RefereeState(cfg=cfg, server=server, order_index=cfg.serve_order.index(server))


def begin_serve(state: RefereeState, now: float) -> tuple[RefereeState, list[Event]]:
    """The ball is tossed for the server: start listening for the serve."""
    if state.phase is not Phase.DEAD_BALL:
        raise ValueError(
            f"a serve can begin only in a dead ball, not in phase {state.phase.value!r}"
        )
    new = replace(state, phase=Phase.SERVE_TOSS, touches=0, last_toucher=None, net_since=None,
                  possession=state.serving_team, possession_start=now, serve_in_play=False)  # fmt: skip
    event = ServeEvent(
        time=now, server=state.server, receiver=state.receiver, attempt=state.attempt
    )
    return new, [event]


def void_rally(state: RefereeState) -> RefereeState:
    """Replay the point: back to a dead ball with the same server, first attempt."""
    if state.phase is Phase.GAME_OVER:
        return state
    return replace(state, phase=Phase.DEAD_BALL, attempt=1, net_since=None)


def _point(
    state: RefereeState, winner: Team, reason: str, now: float, out: list[Event]
) -> RefereeState:
    red, blue = state.score
    red, blue = (red + 1, blue) if winner is Team.RED else (red, blue + 1)
    cfg = state.cfg
    if winner is state.serving_team:
        server, index = partner(state.server), state.order_index
    else:
        index = (state.order_index + 1) % NUM_ROBOTS
        server = cfg.serve_order[index]
    out.append(PointEvent(time=now, team=winner, reason=reason, score=(red, blue)))
    lead = abs(red - blue)
    done = max(red, blue) >= cfg.points_to_win and lead >= cfg.win_by
    new = replace(state, score=(red, blue), server=server, order_index=index, attempt=1,
                  phase=Phase.GAME_OVER if done else Phase.DEAD_BALL, net_since=None,
                  winner=winner if done else None)  # fmt: skip
    if done:
        out.append(GameOverEvent(time=now, winner=winner, score=(red, blue)))
    return new


def _fault(
    state: RefereeState, team: Team, reason: str, now: float, out: list[Event]
) -> RefereeState:
    out.append(FaultEvent(time=now, team=team, reason=reason))
    return _point(state, other_team(team), reason, now, out)


def _service_fault(state: RefereeState, reason: str, now: float, out: list[Event]) -> RefereeState:
    out.append(FaultEvent(time=now, team=state.serving_team, reason=reason, attempt=state.attempt))
    if state.attempt == 1:
        return replace(state, phase=Phase.DEAD_BALL, attempt=2, net_since=None)
    return _point(state, other_team(state.serving_team), reason, now, out)


def _touch(state: RefereeState, robot: int, now: float, out: list[Event]) -> RefereeState:
    if robot == state.last_toucher and now - state.last_touch_time <= state.cfg.touch_window:
        return replace(state, last_touch_time=now)  # The same touch, still going on.
    team = ROBOT_TEAM[robot]
    if state.phase is Phase.SERVE_TOSS:
        if robot != state.server:
            return _service_fault(state, "serve_touched_by_other", now, out)
        out.append(TouchEvent(time=now, robot=robot, team=team, touch=1))
        return replace(
            state, phase=Phase.SERVE_FLIGHT, last_toucher=robot, last_touch_time=now, touches=1
        )
    if state.phase is Phase.SERVE_FLIGHT:
        return _service_fault(
            state,
            "serve_double_touch" if robot == state.server else "serve_touched_by_other",
            now,
            out,
        )
    if team is not state.possession:
        return _fault(state, team, "touch_out_of_turn", now, out)
    if state.serve_in_play and robot != state.receiver:
        return _fault(state, team, "serve_fielded_by_partner", now, out)
    if robot == state.last_toucher:
        return _fault(state, team, "same_robot_twice", now, out)
    touches = state.touches + 1
    if touches > state.cfg.max_touches:
        return _fault(state, team, "too_many_touches", now, out)
    out.append(TouchEvent(time=now, robot=robot, team=team, touch=touches))
    return replace(
        state, touches=touches, last_toucher=robot, last_touch_time=now, serve_in_play=False
    )


def _net(state: RefereeState, event: ContactEvent, out: list[Event]) -> RefereeState:
    now = event.time
    flicker = state.phase is Phase.RALLY and now - state.last_net_time <= state.cfg.pocket_window
    if flicker and state.touches == 0:  # The same bounce, its contact flickering.
        return replace(state, net_since=state.net_start)
    state = replace(state, net_since=now, net_start=now)
    out.append(NetEvent(time=now, pos=event.pos))
    if state.phase is Phase.SERVE_TOSS:
        return _service_fault(state, "toss_dropped", now, out)
    if state.phase is Phase.SERVE_FLIGHT:
        if math.hypot(event.pos[0], event.pos[1]) > state.cfg.pocket_radius:
            return _service_fault(state, "serve_pocket", now, out)
        return replace(state, phase=Phase.RALLY, possession=other_team(state.serving_team), touches=0,
                       last_toucher=None, last_net_time=now, possession_start=now, serve_in_play=True)  # fmt: skip
    if state.touches == 0:
        return _fault(state, other_team(state.possession), "fell_back_on_net", now, out)
    return replace(state, possession=other_team(state.possession), touches=0, last_toucher=None,
                   last_net_time=now, possession_start=now)  # fmt: skip


def _rim(state: RefereeState, event: ContactEvent, out: list[Event]) -> RefereeState:
    now = event.time
    out.append(RimEvent(time=now, pos=event.pos))
    if state.phase is Phase.SERVE_TOSS:
        return _service_fault(state, "toss_dropped", now, out)
    if state.phase is Phase.SERVE_FLIGHT:
        return _service_fault(state, "serve_rim", now, out)
    if state.touches > 0:
        return _fault(state, state.possession, "hit_rim", now, out)
    in_pocket = state.net_since is not None or now - state.last_net_time <= state.cfg.pocket_window
    if not in_pocket:
        return _fault(state, other_team(state.possession), "fell_back_on_rim", now, out)
    if state.serve_in_play:
        return _service_fault(state, "serve_pocket", now, out)
    return state  # A pocket in a rally is legal.


def update_referee(
    state: RefereeState,
    events: tuple[ContactEvent, ...] | list[ContactEvent],
    now: float,
    *,
    dead_ball: tuple[PlayArea, Any, Any] | None = None,
) -> tuple[RefereeState, list[Event]]:
    """Apply the contact `events` (time ordered) and the passage of time up to `now` [s].

    `dead_ball`: without gravity, ``(play area, ball position [m], ball velocity [m/s])`` now, to
    end the point at once on a dead ball (`update_referee_dead_ball`).

    Returns the new state and the game events it produced (`sim.events`): touch, net, rim,
    ground, fault, point, game_over.
    """
    out: list[Event] = []
    for event in events:
        if state.phase in (Phase.DEAD_BALL, Phase.GAME_OVER):
            break
        if not event.begin:
            if event.kind == ContactKind.NET and state.net_since is not None:
                if (
                    event.time - state.net_since > state.cfg.roll_time
                    and state.phase is Phase.RALLY
                ):
                    state = _fault(
                        state, other_team(state.possession), "rolled_on_net", event.time, out
                    )
                    continue
                state = replace(state, net_since=None, last_net_time=event.time)
            continue
        if event.kind == ContactKind.NET:
            state = _net(state, event, out)
        elif event.kind == ContactKind.RIM:
            state = _rim(state, event, out)
        elif event.kind == ContactKind.GROUND:
            out.append(GroundEvent(time=event.time, pos=event.pos))
            if state.phase is Phase.SERVE_TOSS:
                state = _service_fault(state, "toss_dropped", event.time, out)
            elif state.phase is Phase.SERVE_FLIGHT:
                state = _service_fault(state, "serve_missed_net", event.time, out)
            else:
                state = _fault(state, state.possession, "ground", event.time, out)
        else:
            assert event.robot is not None
            state = _touch(state, event.robot, event.time, out)
    if state.phase is Phase.RALLY:
        if state.net_since is not None and now - state.net_since > state.cfg.roll_time:
            state = _fault(state, other_team(state.possession), "rolled_on_net", now, out)
        elif now - state.possession_start > state.cfg.possession_timeout:
            state = _fault(state, state.possession, "possession_timeout", now, out)
    elif state.phase in (Phase.SERVE_TOSS, Phase.SERVE_FLIGHT):
        if now - state.possession_start > state.cfg.possession_timeout:
            state = _service_fault(state, "serve_timeout", now, out)
    if dead_ball is not None:
        state, dead = update_referee_dead_ball(state, *dead_ball, now)
        out.extend(dead)
    return state, out


def compute_time_limit(state: RefereeState) -> float:
    """The sim time [s] after which the passage of time alone ends the point (a ball rolling on
    the net, a possession or serve timeout: `update_referee` faults at any ``now`` past it);
    ``inf`` when no clock runs."""
    cfg = state.cfg
    if state.phase is Phase.RALLY:
        limit = state.possession_start + cfg.possession_timeout
        if state.net_since is not None:
            limit = min(limit, state.net_since + cfg.roll_time)
        return limit
    if state.phase in (Phase.SERVE_TOSS, Phase.SERVE_FLIGHT):
        return state.possession_start + cfg.possession_timeout
    return math.inf


def _next_players(state: RefereeState) -> tuple[int, ...]:
    """The robots allowed to play the ball next."""
    if state.touches >= state.cfg.max_touches:
        return ()
    if state.serve_in_play:
        return (state.receiver,)
    return tuple(r for r in team_robots(state.possession) if r != state.last_toucher)


def update_referee_dead_ball(
    state: RefereeState, area: PlayArea, pos, vel, now: float
) -> tuple[RefereeState, list[Event]]:
    """Without gravity: end the point at once when the ball at `pos` [m] moving at `vel` [m/s]
    is dead (`sim.dead_ball.compute_dead_ball`): a fault of the team to play it (``unreachable``
    or ``out_of_play``), or a serve that misses the net (``serve_missed_net``)."""
    out: list[Event] = []
    if now - state.last_touch_time <= state.cfg.touch_window or state.net_since is not None:
        return state, out  # The ball is still being struck or bouncing: its velocity changes.
    if state.phase is Phase.RALLY:
        reason = compute_dead_ball(area, pos, vel, _next_players(state))
        if reason is not None:
            state = _fault(state, state.possession, reason, now, out)
    elif state.phase is Phase.SERVE_FLIGHT and compute_dead_ball(area, pos, vel, ()) is not None:
        state = _service_fault(state, "serve_missed_net", now, out)
    return state, out
