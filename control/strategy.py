"""Strategy: who plays the ball, pass or spike and where to; the four arms' references every step.

Decisions are made when the ball leaves the net or a robot: the flight is predicted, the earliest
feasible intercept among the eligible robots picks the striker, the intent of the touch comes from
the possession's plan (drawn from the match's one random generator when the possession starts), the
target from the intent, the strike state from the mirror law and the arm's joint plan from the arm
planner. A strike no robot can make is no attempt: the ball drops and the point is lost.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, replace

import numpy as np

from control.arm.osc import OperationalSpaceController
from control.arm.planner import ArmPlanner, JointPlan, PaddleTracker, PlanFailure
from control.ball.aim import compute_best_feed_target
from control.ball.flight import build_flight_config, compute_flight
from control.ball.impact import identify_impact_model
from control.ball.intercept import ArmTiming, build_hitting_zones, compute_intercept
from control.ball.net_replay import ContactReplay
from control.ball.strike import NoStrike, StrikeState, plan_strike
from control.ball.targets import TargetConfig, compute_pass_target, compute_spike_target
from control.kinematics import ArenaKinematics
from control.strategy_config import StrategyConfig
from sim import NUM_ROBOTS, ROBOT_TEAM, ContactKind, Physics
from sim.arena import NET_SURFACE, paddle_geom_name
from sim.constants import Team, team_robots
from sim.params import MatchParams
from sim.referee import Phase, RefereeState

_SPIKE, _PASS, _SERVE = "spike", "pass", "serve"


@dataclass(frozen=True, kw_only=True)
class StrategyState:
    """The strategy's memory (immutable: it is stored in match snapshots as is)."""

    plans: tuple[JointPlan, ...]
    """Current joint plan of each arm."""
    intents: tuple[str, ...] = ()
    """Intents of the possession's remaining touches."""
    striker: int | None = None
    """Robot of the last planned strike."""
    strike_intent: str | None = None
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
    """Plans the play and drives all four arms (operational-space control every step)."""

    def __init__(self, physics: Physics, cfg: StrategyConfig | None = None) -> None:
        self.cfg = cfg = cfg or StrategyConfig()
        self.physics = physics
        arena = physics.cfg
        self.kin = ArenaKinematics(physics.model, arena)
        self.osc = OperationalSpaceController(self.kin)
        self.targets = self.osc.build_targets()
        self.planner = ArmPlanner(self.kin)
        self.tracker = PaddleTracker(self.kin)
        self.zones = build_hitting_zones(arena.bases)
        self.timing = ArmTiming(latency=cfg.arm_latency, speed=cfg.arm_speed)
        self.paddle_model = identify_impact_model(physics.model, paddle_geom_name(0))
        self.net_model = identify_impact_model(physics.model, NET_SURFACE)
        self.replay = ContactReplay(arena, gravity_on=True)
        self.flight = build_flight_config(arena, gravity_on=True)
        self.ready_q = np.asarray(arena.ready_q, dtype=float)
        self.params = MatchParams()
        self.state = StrategyState(plans=tuple(self._hold(r, 0.0) for r in range(NUM_ROBOTS)))
        self.failures: Counter[str] = Counter()
        """Why touches could not be planned (diagnostics only; not part of the state)."""

    # --- every control step -------------------------------------------------------------------
    def compute_torques(self) -> np.ndarray:
        """Joint torques of all arms for the current state, shape (4, 7) [N m]."""
        self.tracker.update_targets(self.state.plans, self.physics.data.time, self.targets)
        return self.osc.update_from_physics(self.physics, self.targets)

    # --- parameters and snapshots -------------------------------------------------------------
    def update_params(self, params: MatchParams) -> None:
        """Use `params` from the next decision on (gravity: the prediction follows at once)."""
        self.params = params
        if (self.flight.gravity > 0) != params.gravity:
            self.flight = build_flight_config(self.physics.cfg, gravity_on=params.gravity)
            self.replay.set_gravity(params.gravity)

    def snapshot(self) -> StrategyState:
        return self.state

    def restore(self, state: StrategyState) -> None:
        self.state = state
        self.tracker.reset()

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
        base = np.asarray(self.physics.cfg.bases[server], dtype=float)
        toward_net = -base / np.linalg.norm(base)
        pos = np.array([*(base + self.cfg.toss_reach * toward_net), self.cfg.toss_height])
        return pos, np.array([0.0, 0.0, self.cfg.toss_speed])

    def begin_serve(
        self, now: float, referee: RefereeState, rng: np.random.Generator
    ) -> list[dict]:
        """Plan the serve of the ball just tossed; the others get ready."""
        plans = tuple(self._hold(r, now) for r in range(NUM_ROBOTS))
        self.state = StrategyState(plans=plans, planned_at=now)
        return self._plan_touch(now, [referee.server], _SERVE, (), rng, feed=referee.receiver)

    def end_rally(self, now: float) -> None:
        """Everybody back to the ready pose."""
        self.state = StrategyState(
            plans=tuple(self._hold(r, now) for r in range(NUM_ROBOTS)), planned_at=now
        )

    def update(self, now, contacts, game_events, referee: RefereeState, rng) -> list[dict]:
        """React to the ball leaving a robot or the net; returns ``attempt`` events.

        The next touch is planned as soon as the ball leaves the striker's paddle (the flight,
        net bounce included, is predicted exactly), so the next robot starts moving early; when
        the ball leaves the net the plan is kept if the ball is where it expected, else redone.
        """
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
                        now, [3 - robot], state.intents[0], state.intents[1:], rng
                    )
                return []
            if robot == state.striker or ROBOT_TEAM[robot] is not referee.possession:
                return self._plan_return(now, robot, referee, rng)
            if referee.touches < 3:  # An unplanned touch (a deflection): the partner spikes.
                return self._plan_touch(now, [3 - robot], _SPIKE, (), rng)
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
                and self._still_on_course(now, state)
            ):
                return []
            return self._plan_return(now, None, referee, rng)
        return []

    def _plan_return(self, now, hitter: int | None, referee: RefereeState, rng) -> list[dict]:
        """Plan the receiving team's first touch of the ball now heading to (or off) the net."""
        if hitter is None:
            team = referee.possession
            serve = referee.serve_in_play
        else:
            team = Team.BLUE if ROBOT_TEAM[hitter] is Team.RED else Team.RED
            serve = referee.phase is Phase.SERVE_FLIGHT
        passes = 0
        if rng.random() < self.params.pass_probability:
            passes = int(rng.integers(1, 3))
        intents = (_PASS,) * passes + (_SPIKE,)
        eligible = [referee.receiver] if serve else list(team_robots(team))
        return self._plan_touch(now, eligible, intents[0], intents[1:], rng)

    def _still_on_course(self, now: float, state: StrategyState) -> bool:
        """Whether the ball, predicted afresh, is where the current strike expects it."""
        physics = self.physics
        path = compute_flight(physics.ball_pos(), physics.ball_vel(), physics.ball_angvel(),
                              cfg=self.flight, t0=now, replay=self.replay)  # fmt: skip
        if not path.ok or state.t_hit > path.t_end:
            return False
        return (
            float(np.linalg.norm(path.position(state.t_hit) - state.ball_at_hit))
            < self.cfg.replan_error
        )

    # --- helpers ------------------------------------------------------------------------------
    def _arm_state(self, robot: int) -> tuple[np.ndarray, np.ndarray]:
        d = self.physics.data
        return d.qpos[self.physics.qpos_idx[robot]].copy(), d.qvel[
            self.physics.dof_idx[robot]
        ].copy()

    def _hold(self, robot: int, now: float) -> JointPlan:
        q, dq = self._arm_state(robot)
        return self.planner.plan_move(
            robot, q, dq, now=now, q_goal=self.ready_q, duration=self.cfg.settle_time
        )

    def _target(
        self, intent: str, robot: int, hit_pos, rng, feed: int | None
    ) -> tuple[np.ndarray, float]:
        p = self.params
        speed = p.ball_speed
        if intent == _PASS:
            partner = 3 - robot
            cfg = TargetConfig(aim_noise=p.aim_noise, pass_time=self.cfg.pass_time)
            q, _ = self._arm_state(partner)
            paddle = self.kin.compute_paddle_pose(partner, q)[0]
            return compute_pass_target(
                partner=self.zones[partner], flight=self.flight, rng=rng, partner_paddle=paddle,
                timing=self.timing, cfg=cfg,
            )  # fmt: skip
        T = (self.cfg.serve_time if intent == _SERVE else self.cfg.spike_time) / speed
        opponents = [r for r in range(NUM_ROBOTS) if ROBOT_TEAM[r] is not ROBOT_TEAM[robot]]
        if intent == _SPIKE and rng.random() < self.cfg.kill_probability:
            cfg = TargetConfig(aim_noise=p.aim_noise, spike_time=T)
            return compute_spike_target(
                hit_pos, opponents=[self.zones[r] for r in opponents], net=self.net_model,
                flight=self.flight, rng=rng, cfg=cfg,
            )  # fmt: skip
        zones = [self.zones[r] for r in ([feed] if feed is not None else opponents)]
        target = compute_best_feed_target(
            hit_pos, zones=zones, flight_time=T, net=self.net_model, flight=self.flight, rng=rng,
            aim_noise=p.aim_noise,
        )  # fmt: skip
        return target, T

    def _plan_touch(self, now, eligible, intent, rest, rng, feed: int | None = None) -> list[dict]:
        physics = self.physics
        path = compute_flight(
            physics.ball_pos(), physics.ball_vel(), physics.ball_angvel(), cfg=self.flight, t0=now,
            replay=self.replay,
        )  # fmt: skip
        paddles = [
            self.kin.compute_paddle_pose(r, self._arm_state(r)[0])[0] for r in range(NUM_ROBOTS)
        ]
        order = []
        for robot in eligible:
            icpt = compute_intercept(path, self.zones, now=now, eligible=[robot],
                                     paddles=paddles, timing=self.timing)  # fmt: skip
            if icpt is not None:
                order.append((icpt.time, robot, icpt))
        order.sort(key=lambda item: item[0])
        if not order:
            self.failures[f"{intent}: no intercept ({path.end})"] += 1
        for _, robot, icpt in order:
            for choice in (intent, _SPIKE) if intent == _PASS else (intent,):
                events = self._plan_strike(now, path, paddles, robot, icpt, choice, rest, rng, feed)
                if events:
                    return events
        return []

    def _plan_strike(self, now, path, paddles, robot, icpt, intent, rest, rng, feed) -> list[dict]:
        """`robot`'s strike with `intent`, trying delays and flight times; [] if none works."""
        if intent != _PASS:
            rest = ()  # A spike ends the possession's plan.
        target, T = self._target(intent, robot, icpt.pos, rng, feed)
        q, dq = self._arm_state(robot)
        delays = self.cfg.strike_delays
        if intent == _SERVE and not self.params.gravity:  # The ball waits in the air: take time.
            delays = tuple(d + 0.4 for d in delays)
        tries = [(d, f) for d in delays for f in self.cfg.flight_time_factors]
        if intent == _PASS:  # Passes are hard for the arm; the spike is the fallback.
            tries = tries[: self.cfg.pass_tries]
        for delay, factor in tries:
            strike = plan_strike(
                path, robot=robot, zone=self.zones[robot], target=target, flight_time=T * factor,
                now=now + delay, paddle=self.paddle_model, flight=self.flight,
                paddle_pos=paddles[robot], timing=self.timing,
            )  # fmt: skip
            if isinstance(strike, NoStrike):
                self.failures[f"{intent}: {strike.reason}"] += 1
                continue
            plan = self.planner.plan_strike(
                robot, q, dq, now=now, t_hit=strike.t_hit, face_pos=strike.face_pos,
                normal=strike.normal, paddle_speed=strike.paddle_speed, ready_q=self.ready_q,
            )  # fmt: skip
            if isinstance(plan, PlanFailure):
                self.failures[f"{intent}: arm: {plan.reason.split(':')[0]}"] += 1
                continue
            return self._commit(now, robot, intent, rest, plan, strike)
        return []

    def _commit(self, now, robot, intent, rest, plan: JointPlan, strike: StrikeState) -> list[dict]:
        plans = list(self.state.plans)
        plans[robot] = plan
        self.state = replace(self.state, plans=tuple(plans), intents=tuple(rest), striker=robot,
                             strike_intent=intent, planned_at=now, t_hit=float(strike.t_hit),
                             ball_at_hit=strike.ball_pos.copy())  # fmt: skip
        return [{
            "type": "attempt", "time": now, "robot": robot, "intent": intent,
            "intercept": [float(x) for x in strike.ball_pos], "t_hit": float(strike.t_hit),
            "target": [float(x) for x in strike.target],
        }]  # fmt: skip
