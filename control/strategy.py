"""Strategy: who plays the ball, pass or spike and where to. Decisions only: it chooses the arms'
joint plans, and the arm driver (`control.driver`) turns them into torques at the control rate.

Decisions are made when the ball leaves the net or a robot (and when gravity is switched): who may
play the ball next, with what intent (the possession's plan, drawn from the match's one random
generator when the possession starts), and whether the current plan still holds. How a touch is
made (prediction, intercept, target, strike, arm plan) is `control.touch.TouchPlanner`'s; the
earliest feasible intercept among the eligible robots picks the striker. A strike no robot can
make is no attempt: the ball drops and the point is lost.

Decisions read a copied `sim.physics.Observation` of the world, never MjData.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, replace

import mujoco
import numpy as np

from control.arm.joint_plan import JointPlan
from control.kinematics import ArenaKinematics
from control.strategy_config import StrategyConfig
from control.touch import PlannedTouch, TouchPlanner
from sim import ROBOT_TEAM, ArenaConfig, ContactKind
from sim.constants import other_team, partner, team_robots
from sim.contacts import ContactEvent
from sim.events import AttemptEvent, Intent
from sim.params import MatchParams
from sim.physics_records import Observation
from sim.referee_state import Phase, RefereeState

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
        self.touch = TouchPlanner(arena, mj_model, kin, cfg)
        """How touches are made (prediction, intercept, aim, strike, arm plan)."""
        self.params = MatchParams()
        self.state = StrategyState(plans=self.touch.hold_all(obs))
        self._pending: _Pending | None = None
        self.steps = 0
        """Planning steps taken so far (the match runs at most one per tick)."""

    @property
    def plans(self) -> tuple[JointPlan, ...]:
        """The joint plan each arm follows now."""
        return self.state.plans

    # --- parameters and snapshots -------------------------------------------------------------
    def update_params(self, params: MatchParams) -> None:
        """Use `params` from the next decision on (gravity: the prediction follows at once)."""
        self.params = params
        self.touch.update_params(params)

    @property
    def failures(self) -> Counter[str]:
        """Why touches could not be planned (diagnostics only; not part of the state)."""
        return self.touch.failures

    def compute_toss(self, server: int) -> tuple[np.ndarray, np.ndarray]:
        """Where the ball appears for `server`'s serve and its velocity (see `TouchPlanner`)."""
        return self.touch.compute_toss(server)

    def snapshot(self) -> StrategyState:
        return self.state

    def restore(self, state: StrategyState) -> None:
        self.state = state
        self._pending = None
        self.touch.planner.forget()  # Replayed from here, planning costs what it cost the first time.

    @property
    def busy(self) -> bool:
        """A touch is being planned (one step per tick: see `continue_planning`); snapshots taken
        now would miss that work, so keyframes wait until it is done."""
        return self._pending is not None

    def continue_planning(self, obs: Observation) -> list[AttemptEvent]:
        """One more step of the touch being planned (at most one part of an arm plan, a few ms): its attempt
        once it is planned, ``[]`` while it is not (or when nothing works)."""
        pending = self._pending
        if pending is None:
            return []
        self.steps += 1
        step = next(pending.steps, _DONE)
        if step is None:
            return []
        self._pending = None
        if isinstance(step, PlannedTouch):
            return self._commit(obs, step, pending.decided_at)
        return self._abandon(obs) if pending.abandon else []

    # --- decisions ----------------------------------------------------------------------------
    def begin_serve(
        self, obs: Observation, referee: RefereeState, rng: np.random.Generator
    ) -> list[AttemptEvent]:
        """Plan the serve of the ball just tossed; the others get ready."""
        self.state = StrategyState(plans=self.touch.hold_all(obs), planned_at=obs.time)
        self._pending = None
        return self._plan_touch(obs, [referee.server], _SERVE, (), rng, feed=referee.receiver)

    def end_rally(self, obs: Observation) -> None:
        """Everybody back to the ready pose."""
        self.state = StrategyState(plans=self.touch.hold_all(obs), planned_at=obs.time)
        self._pending = None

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
        path, not_before = self.touch.predict(obs), None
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
        return self._plan_touch(obs, [state.striker], state.strike_intent, state.intents, rng,
                                feed=feed, path=path, not_before=not_before, abandon=True)  # fmt: skip

    def _abandon(self, obs: Observation) -> list[AttemptEvent]:
        """The planned strike cannot happen any more: everybody back to the ready pose."""
        self.state = StrategyState(plans=self.touch.hold_all(obs), planned_at=obs.time,
                                   hitter=self.state.hitter)  # fmt: skip
        self._pending = None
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
            striker, intent = state.striker, state.strike_intent
            own = striker is not None and ROBOT_TEAM[striker] is referee.possession
            if (
                own
                and state.t_hit is not None
                and state.t_hit > now
                and self.touch.still_on_course(obs, state.t_hit, state.ball_at_hit, intent)
            ):
                return []
            if own:  # The ball strays from the plan: the same touch again, the plan kept.
                team = list(team_robots(referee.possession))
                eligible = [referee.receiver] if referee.serve_in_play else team
                return self._plan_touch(obs, eligible, intent or _SPIKE, state.intents, rng)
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
            passes = int(rng.integers(1, self.cfg.max_passes + 1))
        intents = (_PASS,) * passes + (_SPIKE,)
        eligible = [referee.receiver] if serve else list(team_robots(team))
        return self._plan_touch(obs, eligible, intents[0], intents[1:], rng)

    # --- helpers ------------------------------------------------------------------------------
    def _plan_touch(self, obs: Observation, eligible, intent: Intent, rest, rng, *,
                    abandon: bool = False, **kwargs) -> list[AttemptEvent]:  # fmt: skip
        """Start planning the touch (`TouchPlanner.plan_touch_steps`, replacing any being
        planned) and take its first step now. `abandon`: if nothing works, drop the current plan."""
        steps = self.touch.plan_touch_steps(obs, eligible, intent, rest, rng,
                                            plans=self.state.plans, **kwargs)  # fmt: skip
        self._pending = _Pending(steps=steps, decided_at=obs.time, abandon=abandon)
        return self.continue_planning(obs)

    def _commit(
        self, obs: Observation, touch: PlannedTouch, decided_at: float
    ) -> list[AttemptEvent]:
        """The arm follows the touch's plan; the attempt is emitted (at the time it is sent)."""
        now, strike = obs.time, touch.strike
        plans = list(self.state.plans)
        plans[touch.robot] = touch.plan
        self.state = replace(self.state, plans=tuple(plans), intents=touch.rest,
                             striker=touch.robot, strike_intent=touch.intent,
                             planned_at=decided_at, t_hit=float(strike.t_hit),
                             ball_at_hit=strike.ball_pos.copy())  # fmt: skip
        return [AttemptEvent(
            time=now, robot=touch.robot, intent=touch.intent, t_hit=float(strike.t_hit),
            intercept=_vec3(strike.ball_pos), target=_vec3(strike.target), aim=touch.aim,
        )]  # fmt: skip


@dataclass(eq=False)
class _Pending:
    """A touch being planned, one step per tick."""

    steps: Iterator[PlannedTouch | None]
    decided_at: float
    """Sim time of the decision [s]."""
    abandon: bool
    """Drop the current plan if nothing works."""


_DONE = object()


def _vec3(v) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))
