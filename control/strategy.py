"""Strategy: who plays the ball, pass or spike and where to. Decisions only: it chooses the arms'
joint plans, and the arm driver (`control.driver`) turns them into torques every substep.

Decisions are made when the ball leaves the net or a robot: the flight is predicted, the earliest
feasible intercept among the eligible robots picks the striker, the intent of the touch comes from
the possession's plan (drawn from the match's one random generator when the possession starts), the
target from the intent, the strike state from the mirror law and the arm's joint plan from the arm
planner. A strike no robot can make is no attempt: the ball drops and the point is lost.

Decisions read a copied `sim.physics.Observation` of the world, never MjData.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, replace

import mujoco
import numpy as np

from control.arm.joint_plan import JointPlan
from control.arm.planner import ArmPlanner, PlanFailure
from control.ball.aim import compute_best_feed_target, compute_pass_target, compute_spike_target
from control.ball.flight import build_flight_config, compute_flight
from control.ball.impact import identify_impact_model
from control.ball.intercept import ArmTiming, build_hitting_zones, compute_intercept
from control.ball.net_replay import ContactReplay
from control.ball.strike import NoStrike, StrikeState, compute_strike
from control.kinematics import ArenaKinematics
from control.strategy_config import StrategyConfig
from sim import NUM_ROBOTS, ROBOT_TEAM, ArenaConfig, ContactKind
from sim.arena import NET_SURFACE, paddle_geom_name
from sim.constants import opponents, other_team, partner, team_robots
from sim.contacts import ContactEvent
from sim.events import AttemptEvent, Intent
from sim.params import MatchParams
from sim.physics import Observation
from sim.referee import Phase, RefereeState

_SPIKE, _PASS, _SERVE = Intent.SPIKE, Intent.PASS, Intent.SERVE


@dataclass(frozen=True, kw_only=True)
class StrategyState:
    """The strategy's memory (immutable: it is stored in match snapshots as is)."""

    plans: tuple[JointPlan, ...]
    """Current joint plan of each arm."""
    intents: tuple[Intent, ...] = ()
    """Intents of the possession's remaining touches."""
    striker: int | None = None
    """Robot of the last planned strike."""
    strike_intent: Intent | None = None
    """Intent of that strike."""
    planned_at: float = -math.inf
    """Time of the last decision [s]."""
    t_hit: float | None = None
    """Planned contact time of that strike [s]."""
    hitter: int | None = None
    """Robot the ball last left (its leaving was already acted on)."""
    ball_at_hit: np.ndarray | None = None
    """Predicted ball centre at `t_hit`, shape (3,) [m]."""


class Strategy:
    """Plans the play: which robot strikes, with what intent and target, and every arm's plan."""

    def __init__(
        self,
        arena: ArenaConfig,
        mj_model: mujoco.MjModel,
        kin: ArenaKinematics,
        obs: Observation,
        cfg: StrategyConfig | None = None,
    ) -> None:
        self.cfg = cfg = cfg or StrategyConfig()
        self.arena = arena
        self.kin = kin
        self.planner = ArmPlanner(kin)
        self.zones = build_hitting_zones(arena.bases)
        self.timing = ArmTiming(latency=cfg.arm_latency, speed=cfg.arm_speed)
        self.paddle_model = identify_impact_model(mj_model, paddle_geom_name(0))
        self.net_model = identify_impact_model(mj_model, NET_SURFACE)
        self.replay = ContactReplay(arena, gravity_on=True)
        self.flight = build_flight_config(arena, gravity_on=True)
        self.ready_q = np.asarray(arena.ready_q, dtype=float)
        self.params = MatchParams()
        self.state = StrategyState(plans=self._hold_all(obs))
        self.failures: Counter[str] = Counter()
        """Why touches could not be planned (diagnostics only; not part of the state)."""

    @property
    def plans(self) -> tuple[JointPlan, ...]:
        """The joint plan each arm follows now."""
        return self.state.plans

    # --- parameters and snapshots -------------------------------------------------------------
    def update_params(self, params: MatchParams) -> None:
        """Use `params` from the next decision on (gravity: the prediction follows at once)."""
        self.params = params
        if (self.flight.gravity > 0) != params.gravity:
            self.flight = build_flight_config(self.arena, gravity_on=params.gravity)
            self.replay.set_gravity(params.gravity)

    def snapshot(self) -> StrategyState:
        return self.state

    def restore(self, state: StrategyState) -> None:
        self.state = state

    # --- decisions ----------------------------------------------------------------------------
    def compute_toss(self, server: int) -> tuple[np.ndarray, np.ndarray]:
        """Where the ball appears for `server`'s serve and its velocity: ``(pos [m], vel [m/s])``.

        Rising with gravity on (it comes back down through the hitting zone); without gravity at
        rest `float_gap` in front of the server's ready paddle face.
        """
        if not self.params.gravity:
            # The ball waits in front of the ready paddle's face, where the arm pushes it.
            pos, rot = self.kin.compute_paddle_transform(server, self.ready_q)
            return pos + self.cfg.float_gap * rot[:, 2], np.zeros(3)
        base = np.asarray(self.arena.bases[server], dtype=float)
        toward_net = -base / np.linalg.norm(base)
        pos = np.array([*(base + self.cfg.toss_reach * toward_net), self.cfg.toss_height])
        return pos, np.array([0.0, 0.0, self.cfg.toss_speed])

    def begin_serve(
        self, obs: Observation, referee: RefereeState, rng: np.random.Generator
    ) -> list[AttemptEvent]:
        """Plan the serve of the ball just tossed; the others get ready."""
        self.state = StrategyState(plans=self._hold_all(obs), planned_at=obs.time)
        return self._plan_touch(obs, [referee.server], _SERVE, (), rng, feed=referee.receiver)

    def end_rally(self, obs: Observation) -> None:
        """Everybody back to the ready pose."""
        self.state = StrategyState(plans=self._hold_all(obs), planned_at=obs.time)

    def replan(
        self, obs: Observation, referee: RefereeState, rng: np.random.Generator
    ) -> list[AttemptEvent]:
        """The ball's flight changed (gravity switched): plan the expected strike again.

        The striker still to play the ball predicts its flight afresh under the new gravity and
        plans its touch again (same intent and rest of the possession's plan); no strike ahead,
        nothing to do.
        """
        state = self.state
        if (
            referee.phase not in (Phase.SERVE_TOSS, Phase.SERVE_FLIGHT, Phase.RALLY)
            or state.striker is None
            or state.strike_intent is None
            or state.t_hit is None
            or state.t_hit <= obs.time
        ):
            return []
        feed = referee.receiver if state.strike_intent is _SERVE else None
        path, not_before = self._predict(obs), None
        if (
            ROBOT_TEAM[state.striker] is not referee.possession
            and state.strike_intent is not _SERVE
        ):
            # An opponent may play the ball only once it has touched the net.
            nets = [c.time for c in path.contacts if c.kind is ContactKind.NET]
            if not nets:
                self.failures["replan: the ball no longer reaches the net"] += 1
                return self._abandon(obs)
            not_before = nets[0]
        events = self._plan_touch(obs, [state.striker], state.strike_intent, state.intents, rng,
                                  feed=feed, path=path, not_before=not_before)  # fmt: skip
        return events or self._abandon(obs)

    def _abandon(self, obs: Observation) -> list[AttemptEvent]:
        """The planned strike cannot happen any more: everybody back to the ready pose."""
        self.state = StrategyState(plans=self._hold_all(obs), planned_at=obs.time,
                                   hitter=self.state.hitter)  # fmt: skip
        return []

    def update(
        self,
        obs: Observation,
        contacts: tuple[ContactEvent, ...],
        referee: RefereeState,
        rng: np.random.Generator,
    ) -> list[AttemptEvent]:
        """React to the ball leaving a robot or the net; returns ``attempt`` events.

        The next touch is planned as soon as the ball leaves the striker's paddle (the flight,
        net bounce included, is predicted exactly), so the next robot starts moving early; when
        the ball leaves the net the plan is kept if the ball is where it expected, else redone.
        """
        now = obs.time
        if referee.phase not in (Phase.RALLY, Phase.SERVE_FLIGHT):
            return []
        left = [e for e in contacts if not e.begin]
        if not left:
            return []
        state = self.state
        robots = [e.robot for e in left if e.robot is not None]
        if robots:
            robot = robots[-1]
            if robot == state.hitter:
                return []  # The same touch ending on another of its bodies.
            self.state = state = replace(state, hitter=robot)
            if robot == state.striker and state.strike_intent == _PASS:
                if state.intents:
                    return self._plan_touch(
                        obs, [partner(robot)], state.intents[0], state.intents[1:], rng
                    )
                return []
            if robot == state.striker or ROBOT_TEAM[robot] is not referee.possession:
                return self._plan_return(obs, robot, referee, rng)
            if referee.touches < referee.cfg.max_touches:  # A deflection: the partner spikes.
                return self._plan_touch(obs, [partner(robot)], _SPIKE, (), rng)
            return []
        if any(e.kind == ContactKind.NET for e in left) and referee.phase is Phase.RALLY:
            if now - state.planned_at < 0.03:
                return []
            striker = state.striker
            if (
                striker is not None
                and ROBOT_TEAM[striker] is referee.possession
                and state.t_hit is not None
                and state.t_hit > now
                and self._still_on_course(obs, state.t_hit, state.ball_at_hit)
            ):
                return []
            return self._plan_return(obs, None, referee, rng)
        return []

    def _plan_return(
        self, obs: Observation, hitter: int | None, referee: RefereeState, rng
    ) -> list[AttemptEvent]:
        """Plan the receiving team's first touch of the ball now heading to (or off) the net."""
        if hitter is None:
            team = referee.possession
            serve = referee.serve_in_play
        else:
            team = other_team(ROBOT_TEAM[hitter])
            serve = referee.phase is Phase.SERVE_FLIGHT
        passes = 0
        if rng.random() < self.params.pass_probability:
            passes = int(rng.integers(1, 3))
        intents = (_PASS,) * passes + (_SPIKE,)
        eligible = [referee.receiver] if serve else list(team_robots(team))
        return self._plan_touch(obs, eligible, intents[0], intents[1:], rng)

    def _predict(self, obs: Observation):
        return compute_flight(obs.ball_pos, obs.ball_vel, obs.ball_angvel, cfg=self.flight,
                              t0=obs.time, replay=self.replay)  # fmt: skip

    def _still_on_course(self, obs: Observation, t_hit: float, ball_at_hit) -> bool:
        """Whether the ball, predicted afresh, is where the current strike expects it."""
        path = self._predict(obs)
        if not path.ok or t_hit > path.t_end:
            return False
        return float(np.linalg.norm(path.position(t_hit) - ball_at_hit)) < self.cfg.replan_error

    # --- helpers ------------------------------------------------------------------------------
    def _hold_all(self, obs: Observation) -> tuple[JointPlan, ...]:
        """Every arm back to the ready pose from where it is."""
        return tuple(
            self.planner.plan_move(
                r,
                obs.arm_q[r].copy(),
                obs.arm_dq[r].copy(),
                now=obs.time,
                q_goal=self.ready_q,
                duration=self.cfg.settle_time,
            )  # fmt: skip
            for r in range(NUM_ROBOTS)
        )

    def _target(
        self, obs: Observation, intent: Intent, robot: int, hit_pos, rng, feed: int | None
    ) -> tuple[np.ndarray, float]:
        p = self.params
        speed = p.ball_speed
        if intent == _PASS:
            mate = partner(robot)
            paddle = self.kin.compute_paddle_pose(mate, obs.arm_q[mate].copy())[0]
            return compute_pass_target(
                partner=self.zones[mate], flight=self.flight, rng=rng,
                flight_time=self.cfg.pass_time, aim_noise=p.aim_noise, partner_paddle=paddle,
                timing=self.timing,
            )  # fmt: skip
        T = (self.cfg.serve_time if intent == _SERVE else self.cfg.spike_time) / speed
        others = opponents(robot)
        if intent == _SPIKE and rng.random() < self.cfg.kill_probability:
            target = compute_spike_target(
                hit_pos, opponents=[self.zones[r] for r in others], net=self.net_model,
                flight=self.flight, rng=rng, flight_time=T, aim_noise=p.aim_noise,
            )  # fmt: skip
            return target, T
        zones = [self.zones[r] for r in ([feed] if feed is not None else others)]
        target = compute_best_feed_target(
            hit_pos, zones=zones, flight_time=T, net=self.net_model, flight=self.flight, rng=rng,
            aim_noise=p.aim_noise,
        )  # fmt: skip
        return target, T

    def _plan_touch(
        self,
        obs: Observation,
        eligible,
        intent: Intent,
        rest,
        rng,
        feed: int | None = None,
        path=None,
        not_before: float | None = None,
    ) -> list[AttemptEvent]:
        """Plan the touch of the first of `eligible` to reach the ball (no earlier than
        `not_before` [s], e.g. the net contact an opponent must wait for)."""
        path = path or self._predict(obs)
        now = obs.time if not_before is None else max(obs.time, not_before)
        paddles = [
            self.kin.compute_paddle_pose(r, obs.arm_q[r].copy())[0] for r in range(NUM_ROBOTS)
        ]
        order = []
        for robot in eligible:
            icpt = compute_intercept(path, self.zones, now=now, eligible=[robot],
                                     paddles=paddles, timing=self.timing)  # fmt: skip
            if icpt is not None:
                order.append((icpt.time, robot, icpt))
        order.sort(key=lambda item: item[0])
        if not order:
            self.failures[f"{intent.value}: no intercept ({path.end})"] += 1
        for _, robot, icpt in order:
            for choice in (intent, _SPIKE) if intent == _PASS else (intent,):
                events = self._try_strikes(
                    obs, path, paddles, robot, icpt, choice, rest, rng, feed, now
                )
                if events:
                    return events
        return []

    def _try_strikes(
        self, obs, path, paddles, robot, icpt, intent: Intent, rest, rng, feed, earliest: float
    ) -> list[AttemptEvent]:
        """`robot`'s strike with `intent` no earlier than `earliest` [s], trying delays and flight
        times; [] if none works."""
        now = obs.time
        if intent != _PASS:
            rest = ()  # A spike ends the possession's plan.
        target, T = self._target(obs, intent, robot, icpt.pos, rng, feed)
        q, dq = obs.arm_q[robot].copy(), obs.arm_dq[robot].copy()
        delays = self.cfg.strike_delays
        if intent == _SERVE and not self.params.gravity:  # The ball waits in the air: take time.
            delays = tuple(d + 0.4 for d in delays)
        tries = [(d, f) for d in delays for f in self.cfg.flight_time_factors]
        if intent == _PASS:  # Passes are hard for the arm; the spike is the fallback.
            tries = tries[: self.cfg.pass_tries]
        for delay, factor in tries:
            strike = compute_strike(
                path, robot=robot, zone=self.zones[robot], target=target, flight_time=T * factor,
                now=earliest + delay, paddle=self.paddle_model, flight=self.flight,
                paddle_pos=paddles[robot], timing=self.timing,
            )  # fmt: skip
            if isinstance(strike, NoStrike):
                self.failures[f"{intent.value}: {strike.reason}"] += 1
                continue
            plan = self.planner.plan_strike(
                robot, q, dq, now=now, t_hit=strike.t_hit, face_pos=strike.face_pos,
                normal=strike.normal, paddle_speed=strike.paddle_speed, ready_q=self.ready_q,
            )  # fmt: skip
            if isinstance(plan, PlanFailure):
                self.failures[f"{intent.value}: arm: {plan.reason.split(':')[0]}"] += 1
                continue
            return self._commit(now, robot, intent, rest, plan, strike)
        return []

    def _commit(
        self, now: float, robot: int, intent: Intent, rest, plan: JointPlan, strike: StrikeState
    ) -> list[AttemptEvent]:
        plans = list(self.state.plans)
        plans[robot] = plan
        self.state = replace(self.state, plans=tuple(plans), intents=tuple(rest), striker=robot,
                             strike_intent=intent, planned_at=now, t_hit=float(strike.t_hit),
                             ball_at_hit=strike.ball_pos.copy())  # fmt: skip
        return [AttemptEvent(
            time=now, robot=robot, intent=intent, t_hit=float(strike.t_hit),
            intercept=_vec3(strike.ball_pos), target=_vec3(strike.target),
        )]  # fmt: skip


def _vec3(v) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))
