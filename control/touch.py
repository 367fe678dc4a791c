"""How a touch is made: the ball's flight predicted, the earliest intercept, the target of the
intent, the strike state by the mirror law and the arm's joint plan within the Panda's limits.

`TouchPlanner` answers "can one of these robots play the ball with this intent, and how?"; the
strategy (`control.strategy`) decides who should try, with what intent, and when.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Generator, Iterator, Sequence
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
from control.ball.path import FlightPath
from control.ball.strike import NoStrike, StrikeState, compute_strike
from control.kinematics import ArenaKinematics
from control.strategy_config import StrategyConfig
from sim import NUM_ROBOTS, ArenaConfig
from sim.arena import NET_SURFACE, paddle_geom_name
from sim.constants import opponents, partner
from sim.events import Aim, Intent
from sim.params import MatchParams
from sim.physics_records import Observation

_SPIKE, _PASS, _SERVE = Intent.SPIKE, Intent.PASS, Intent.SERVE


@dataclass(frozen=True, kw_only=True, eq=False)
class PlannedTouch:
    """A touch that can be made."""

    robot: int
    """The robot that plays the ball."""
    intent: Intent
    """Its intent (a pass the arm cannot make falls back to a spike)."""
    rest: tuple[Intent, ...]
    """Intents of the possession's touches after this one."""
    plan: JointPlan
    """The arm's joint plan through the strike."""
    strike: StrikeState
    """Contact time, ball and paddle state at contact, target."""
    aim: Aim | None = None
    """A spike's or serve's purpose (feed or kill); ``None`` for a pass."""


class TouchPlanner:
    """Plans touches for the strategy; holds the ball and arm models it needs."""

    def __init__(
        self,
        arena: ArenaConfig,
        mj_model: mujoco.MjModel,
        kin: ArenaKinematics,
        cfg: StrategyConfig,
    ) -> None:
        self.cfg = cfg
        self.arena = arena
        self.kin = kin
        self.planner = ArmPlanner(kin)
        self.zones = build_hitting_zones(arena.bases)
        self.timing = ArmTiming(latency=cfg.arm_latency, speed=cfg.arm_speed)
        self.paddle_model = replace(
            identify_impact_model(mj_model, paddle_geom_name(0)), give=cfg.paddle_give
        )
        self.net_model = identify_impact_model(mj_model, NET_SURFACE)
        self.replay = ContactReplay(arena, gravity_on=True)
        self.flight = build_flight_config(arena, gravity_on=True)
        self.ready_q = np.asarray(arena.ready_q, dtype=float)
        self.params = MatchParams()
        self.failures: Counter[str] = Counter()
        """Why touches could not be planned (diagnostics only; not part of any state)."""

    def update_params(self, params: MatchParams) -> None:
        """Use `params` from the next plan on (gravity: the prediction follows at once)."""
        self.params = params
        if (self.flight.gravity > 0) != params.gravity:
            self.flight = build_flight_config(self.arena, gravity_on=params.gravity)
            self.replay.set_gravity(params.gravity)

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

    def predict(self, obs: Observation) -> FlightPath:
        """The ball's flight from `obs` under the current gravity."""
        return compute_flight(obs.ball_pos, obs.ball_vel, obs.ball_angvel, cfg=self.flight,
                              t0=obs.time, replay=self.replay)  # fmt: skip

    def still_on_course(self, obs: Observation, t_hit: float, ball_at_hit, intent) -> bool:
        """Whether the ball, predicted afresh, is where the current strike with `intent` expects
        it (within `replan_error`, or `pass_replan_error` for a pass)."""
        path = self.predict(obs)
        if not path.ok or t_hit > path.t_end:
            return False
        tol = self.cfg.pass_replan_error if intent == _PASS else self.cfg.replan_error
        return float(np.linalg.norm(path.position(t_hit) - ball_at_hit)) < tol

    def hold_all(self, obs: Observation) -> tuple[JointPlan, ...]:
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
    ) -> tuple[np.ndarray, float, Aim | None]:
        """Target [m], flight time [s] and purpose of `robot`'s touch with `intent`."""
        p = self.params
        speed = p.ball_speed
        if intent == _PASS:
            mate = partner(robot)
            paddle = self.kin.compute_paddle_pose(mate, obs.arm_q[mate].copy())[0]
            target, T = compute_pass_target(
                partner=self.zones[mate], flight=self.flight, rng=rng,
                flight_time=self.cfg.pass_time if p.gravity else self.cfg.float_pass_time,
                aim_noise=p.aim_noise, partner_paddle=paddle,
                timing=self.timing, hit_pos=hit_pos,
            )  # fmt: skip
            return target, T, None
        T = (self.cfg.serve_time if intent == _SERVE else self.cfg.spike_time) / speed
        others = opponents(robot)
        if intent == _SPIKE and rng.random() < self.cfg.kill_probability:
            target = compute_spike_target(
                hit_pos, opponents=[self.zones[r] for r in others], net=self.net_model,
                flight=self.flight, rng=rng, flight_time=T, aim_noise=p.aim_noise,
            )  # fmt: skip
            return target, T, Aim.KILL
        zones = [self.zones[r] for r in ([feed] if feed is not None else others)]
        target = compute_best_feed_target(
            hit_pos, zones=zones, flight_time=T, net=self.net_model, flight=self.flight, rng=rng,
            aim_noise=p.aim_noise,
        )  # fmt: skip
        return target, T, Aim.FEED

    def plan_touch(self, obs: Observation, eligible, intent: Intent, rest, rng,
                   **kwargs) -> PlannedTouch | None:  # fmt: skip
        """`plan_touch_steps` run to the end: the touch, or ``None``."""
        for step in self.plan_touch_steps(obs, eligible, intent, rest, rng, **kwargs):
            if step is not None:
                return step
        return None

    def plan_touch_steps(
        self,
        obs: Observation,
        eligible,
        intent: Intent,
        rest,
        rng,
        feed: int | None = None,
        path=None,
        not_before: float | None = None,
        plans: Sequence[JointPlan] | None = None,
    ) -> Iterator[PlannedTouch | None]:
        """The touch of the first of `eligible` to reach the ball (no earlier than `not_before`
        [s], e.g. the net contact an opponent must wait for), planned step by step.

        Yields ``None`` once the target is chosen, after each strike try without a strike
        solution, between the parts of each arm plan (`ArmPlanner.plan_strike_steps`, a few ms
        each) and after each arm plan that failed, and the `PlannedTouch` when one works; ends
        without one
        when nothing works. A caller may run one step per tick, so that planning never holds a
        tick for long. `plans`: the arms' current joint plans (a pass's partner is checked from
        where its plan has it when the pass leaves; default: where it is now, at rest).
        """
        path = path or self.predict(obs)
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
        # A pass is tried by each robot in turn before anyone falls back to a spike.
        for choice in (intent, _SPIKE) if intent == _PASS else (intent,):
            for _, robot, icpt in order:
                for step in self._try_strikes(
                    obs, path, paddles, robot, icpt, choice, rest, rng, feed, now, plans
                ):
                    yield step
                    if step is not None:
                        return

    def _try_strikes(
        self,
        obs,
        path,
        paddles,
        robot,
        icpt,
        intent: Intent,
        rest,
        rng,
        feed,
        earliest: float,
        plans,
    ) -> Iterator[PlannedTouch | None]:
        """`robot`'s strike with `intent` no earlier than `earliest` [s], trying delays and flight
        times: ``None`` after each try without a strike and each failed arm plan, then the touch
        if one works."""
        now = obs.time
        if intent != _PASS:
            rest = ()  # A spike ends the possession's plan.
        target, T, aim = self._target(obs, intent, robot, icpt.pos, rng, feed)
        yield None  # The target is chosen; the arm plans come in the next steps.
        q, dq = obs.arm_q[robot].copy(), obs.arm_dq[robot].copy()
        delays = self.cfg.strike_delays
        if intent == _SERVE and not self.params.gravity:  # The ball waits in the air: take time.
            delays = tuple(d + self.cfg.float_serve_delay for d in delays)
        # (arm reach counted from, earliest strike time, flight time factor)
        tries = [(earliest + d, earliest + d, f) for d in delays
                 for f in self.cfg.flight_time_factors]  # fmt: skip
        if intent == _PASS:
            # Passes are hard for the arm (the spike is the fallback): strike times spread over
            # the in-zone window after the earliest intercept, where the contact is easier.
            lo = max(earliest, icpt.time)
            span = max(icpt.window[1] - lo, 0.0)
            points = (self.cfg.pass_window_points if self.params.gravity
                      else self.cfg.float_pass_window_points)  # fmt: skip
            tries = [(earliest, lo + x * span, f) for x in points
                     for f in self.cfg.pass_time_factors][: self.cfg.pass_tries]  # fmt: skip
        for reach_from, not_before, factor in tries:
            strike = compute_strike(
                path, robot=robot, zone=self.zones[robot], target=target, flight_time=T * factor,
                now=reach_from, not_before=not_before, paddle=self.paddle_model,
                flight=self.flight, paddle_pos=paddles[robot], timing=self.timing,
            )  # fmt: skip
            if isinstance(strike, NoStrike):
                self.failures[f"{intent.value}: {strike.reason}"] += 1
                yield None  # A few ms each: several in a row would hold one tick for long.
                continue
            plan = yield from self._plan_arm(robot, q, dq, now, strike)
            if isinstance(plan, PlanFailure):
                self.failures[f"{intent.value}: arm: {plan.reason.split(':')[0]}"] += 1
                yield None
                continue
            if intent == _PASS:
                yield None  # The partner's strike of this pass is checked in the next steps.
                if not (yield from self._partner_takes(obs, strike, robot, plans)):
                    self.failures["pass: the partner could not play it"] += 1
                    continue
            yield PlannedTouch(robot=robot, intent=intent, rest=tuple(rest), plan=plan,
                               strike=strike, aim=aim)  # fmt: skip
            return

    def _plan_arm(self, robot: int, q, dq, now: float, strike: StrikeState):
        """`robot`'s joint plan from (`q`, `dq`) at `now` [s] through `strike`, back to ready, step
        by step (`ArmPlanner.plan_strike_steps`: use with ``yield from``)."""
        return self.planner.plan_strike_steps(
            robot, q, dq, now=now, t_hit=strike.t_hit, face_pos=strike.face_pos,
            normal=strike.normal, paddle_speed=strike.paddle_speed, ready_q=self.ready_q,
        )  # fmt: skip

    def _partner_takes(
        self, obs, strike: StrikeState, passer: int, plans
    ) -> Generator[None, None, bool]:
        """Whether `passer`'s partner can spike the pass `strike` sends (its predicted flight from
        the paddle, a feed of the opponents without aim noise, the partner's arm from where its
        plan in `plans` has it then, or at rest where it is now): ``None`` after each failed arm
        plan; the answer is the generator's return value.
        The match's random generator is not drawn from (the target has no noise)."""
        mate = partner(passer)
        path = compute_flight(strike.exit_pos, strike.ball_vel_out, cfg=self.flight,
                              t0=strike.t_exit, replay=self.replay)  # fmt: skip
        if plans is not None:
            q, dq, _ = plans[mate].sample(strike.t_exit)
        else:
            q, dq = obs.arm_q[mate].copy(), np.zeros_like(obs.arm_dq[mate])
        paddle = self.kin.compute_paddle_pose(mate, q)[0]
        icpt = compute_intercept(path, self.zones, now=strike.t_exit, eligible=[mate],
                                 paddles=[paddle if r == mate else None for r in range(NUM_ROBOTS)],
                                 timing=self.timing)  # fmt: skip
        if icpt is None:
            return False
        T = self.cfg.spike_time / self.params.ball_speed
        target = compute_best_feed_target(
            icpt.pos, zones=[self.zones[r] for r in opponents(mate)], flight_time=T,
            net=self.net_model, flight=self.flight, rng=np.random.default_rng(0), aim_noise=0.0,
        )  # fmt: skip
        for factor in self.cfg.flight_time_factors[: self.cfg.partner_checks]:
            mate_strike = compute_strike(
                path, robot=mate, zone=self.zones[mate], target=target, flight_time=T * factor,
                now=strike.t_exit, paddle=self.paddle_model, flight=self.flight,
                paddle_pos=paddle, timing=self.timing,
            )  # fmt: skip
            if isinstance(mate_strike, NoStrike):
                continue
            plan = yield from self._plan_arm(mate, q, dq, strike.t_exit, mate_strike)
            if not isinstance(plan, PlanFailure):
                return True
            yield None
        return False
