"""The match loop: ``tick`` = physics (arms driven at the control rate) -> referee -> strategy -> publish.

One thread owns everything here. Commands from other threads are queued (`submit`) and drained
at the start of a tick, so a command never runs in the middle of one.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from control.driver import ArmDriver
from control.strategy import Strategy
from server.attempts import AttemptLog
from server.frames import StateFrame, build_state_frame, compute_body_names
from server.match_config import MatchConfig, MatchSnapshot
from server.quiet_ticks import compute_quiet_ticks
from server.timeline import Timeline
from sim import Physics
from sim.dead_ball import build_play_area
from sim.events import AttemptEvent, Event, ParamChangeEvent, RallyVoidedEvent
from sim.history import History, Keyframe
from sim.params import compute_param_change
from sim.physics_records import PhysicsSnapshot, StepResult
from sim.referee import (
    begin_serve,
    build_referee,
    compute_time_limit,
    update_referee,
    void_rally,
)
from sim.referee_state import Phase, RefereeState

log = logging.getLogger(__name__)


class Match:
    """Plays games of Spikeball deterministically for a seed; seekable back in time."""

    def __init__(
        self,
        cfg: MatchConfig | None = None,
        *,
        publish: Callable[[StateFrame, list[Event]], None] | None = None,
    ):
        self.cfg = cfg or MatchConfig()
        self.physics = Physics(self.cfg.arena)
        self.params = self.cfg.params
        self.rng = np.random.Generator(np.random.PCG64(self.cfg.seed))
        self.driver = ArmDriver(self.physics)
        self.strategy = Strategy(
            self.cfg.arena, self.physics.model, self.driver.kin, self.physics.observe(),
            self.cfg.strategy,
        )  # fmt: skip
        self.driver.update_plans(self.strategy.plans)
        self.body_names = compute_body_names(self.physics.model)
        """Names of the bodies in every `StateFrame` (shared, static)."""
        self.referee = self._new_game_referee(first_server=int(self.rng.integers(4)))
        self.history = History(
            horizon=self.cfg.history_horizon, interval=self.cfg.keyframe_interval
        )
        self.events: list[Event] = []
        """Every event of the timeline so far, in order."""
        self.tick_count = 0
        self.game = 1
        self.scores: tuple = ()
        """Final (red, blue) score of each finished game."""
        self.next_serve = self.cfg.serve_pause
        self._serve_state: PhysicsSnapshot | None = None
        self.play_area = build_play_area(self.cfg.arena, self.cfg.referee)  # For dead balls.
        net = self.cfg.arena.net
        self.attempts = AttemptLog(rim_inner=net.radius - net.rim_radius)
        self.timeline = Timeline()
        """Parameter changes: pending, and applied at their ticks (replayed by a seek)."""
        self._publish = publish
        self.physics.set_gravity(self.params.gravity)
        self.strategy.update_params(self.params)
        self.physics.set_ball(self._parked_ball())

    # --- commands ------------------------------------------------------------------------------
    def set_param(self, name: str, value) -> None:
        """Validate now (raises ``ValueError``, nothing changes) and apply at the next tick."""
        compute_param_change(self.params, name, value)
        self.timeline.submit(name, value)

    def apply_pending(self) -> list[Event]:
        """Apply the submitted changes now, between ticks, as the next tick would; their events."""
        out: list[Event] = []
        self._drain_commands(out)
        self.events.extend(out)
        return out

    @property
    def finished(self) -> bool:
        """All games played."""
        return len(self.scores) >= self.cfg.games

    @property
    def time(self) -> float:
        """Simulation time [s]."""
        return self.physics.time

    # --- the loop ------------------------------------------------------------------------------
    def tick(self) -> list[Event]:
        """Advance one control period; return the events it produced.

        The pipeline: commands -> keyframe -> (toss) -> physics with the arm driver at its rate
        -> referee -> hit-success bookkeeping -> strategy decisions -> publish.
        """
        out: list[Event] = []
        steps = self.strategy.steps
        if not self._start_tick(out):
            return out
        result = self._step_physics(self.cfg.substeps, until_event=False)
        self.tick_count += 1
        self._finish_tick(result, steps, out)
        return out

    def advance(self, ticks: int, *, stop_when_planning: bool = False) -> list[Event]:
        """Play `ticks` ticks (fewer if the match finishes, or with `stop_when_planning` once a
        touch is being planned after the first tick: a caller that publishes between planning
        steps); their events, the same as from as many calls of `tick`.

        Ticks in which nothing but physics can happen are stepped together, in one call of
        `Physics.step` that stops at the first contact event: no command, keyframe, toss,
        planning step or referee deadline falls in them, gravity is on (else every tick checks
        for a dead ball) and there is no publish hook. The tick that ends a stretch with an
        event, a blow-up or a controller failure (the stretch ends at the control step that
        failed) goes on as `tick` would go on after its physics.
        """
        out: list[Event] = []
        done = 0
        while done < ticks and not self.finished:
            if stop_when_planning and done and self.strategy.busy:
                break
            quiet = min(self._count_quiet_ticks(), ticks - done)
            if quiet < 2:
                out.extend(self.tick())
                done += 1
                continue
            steps = self.strategy.steps
            result = self._step_physics(quiet, until_event=True)
            self.tick_count += result.substeps
            done += result.substeps
            if result.events or result.diverged is not None or self.driver.fault is not None:
                tick_out: list[Event] = []
                self._finish_tick(result, steps, tick_out)
                out.extend(tick_out)
        return out

    def _step_physics(self, n: int, *, until_event: bool) -> StepResult:
        """`n` substeps with the arm driver at its rate, ending at a control step that failed;
        anything raised on the way voids the rally like a blow-up (the substeps taken until
        then counted by the time)."""
        start = self.physics.time
        # In a dead ball the referee reads no contact (`update_referee`), so none is classified.
        track = self.referee.phase not in (Phase.DEAD_BALL, Phase.GAME_OVER)
        try:
            return self.physics.step(n, control=self.driver.compute_torques,
                                     period=self.driver.rate.period, until_event=until_event,
                                     halt=self._control_failed, track=track)  # fmt: skip
        except Exception as exc:
            log.exception("physics step failed")
            dt = self.physics.model.opt.timestep
            taken = min(n, max(1, round((self.physics.time - start) / dt)))
            return StepResult(events=(), substeps=taken, diverged=f"control failed: {exc}")

    def _control_failed(self) -> bool:
        """Whether the control step just taken failed (a stretch of ticks ends with it)."""
        return self.driver.fault is not None

    def count_ticks_before(self, end: float, *, at_most: int) -> int:
        """At least 1 and at most `at_most` ticks that all start before sim time `end` [s] (one
        if the next starts there or later: the caller checks the time)."""
        h = self.physics.model.opt.timestep * self.cfg.substeps
        ticks = (end - self.physics.time) / h - 0.5
        return max(1, min(at_most, math.floor(ticks) if ticks < at_most else at_most))

    def _count_quiet_ticks(self) -> int:
        """How many of the next ticks can only step the physics (0: not even the next one)."""
        if (
            self._publish is not None
            or self.cfg.substeps != 1
            or not self.params.gravity
            or self.strategy.busy
            or self.finished
        ):
            return 0
        ref = self.referee
        return compute_quiet_ticks(
            now=self.physics.time, timestep=self.physics.model.opt.timestep,
            starts=(self.history.next_due,
                    self.next_serve - 1e-9 if ref.phase is Phase.DEAD_BALL else math.inf),
            ends=(compute_time_limit(ref),), commands=self.timeline.quiet_ticks(self.tick_count),
        )  # fmt: skip

    def _start_tick(self, out: list[Event]) -> bool:
        """What a tick does before its physics: commands, a keyframe, a toss (False: finished)."""
        self._drain_commands(out)
        if self.finished:
            return False
        now = self.physics.time
        if self.history.due(now) and not self.strategy.busy:
            snap = self.snapshot()
            self.history.update(
                Keyframe(tick=self.tick_count, time=now, payload=snap, nbytes=snap.nbytes)
            )
        if self.referee.phase is Phase.DEAD_BALL and now >= self.next_serve - 1e-9:
            self._toss(now, out)
        return True

    def _finish_tick(self, result: StepResult, steps: int, out: list[Event]) -> None:
        """What a tick does after its physics: referee, attempts, decisions, publishing.

        `steps`: the strategy's planning steps when the tick began (one more at most per tick).
        """
        now = self.physics.time
        fault = self.driver.take_fault()
        if result.diverged is None and fault is not None:
            result = replace(result, diverged=f"control failed: {fault}")
        if result.diverged is not None:
            self._void(now, result.diverged, out)
        else:
            ball = None  # Without gravity a ball nobody can play is dead at once.
            if not self.params.gravity:
                ball = (self.play_area, self.physics.ball_pos(), self.physics.ball_vel())
            self.referee, game_events = update_referee(self.referee, result.events, now,
                                                       dead_ball=ball)  # fmt: skip
            out.extend(self.attempts.update(game_events, now))
            if game_events and self.referee.phase in (Phase.DEAD_BALL, Phase.GAME_OVER):
                self._after_point(now, out)
            elif self.referee.phase in (Phase.RALLY, Phase.SERVE_FLIGHT, Phase.SERVE_TOSS) and (
                result.events or self.strategy.busy  # Else there is nothing to decide.
            ):
                obs = self.physics.observe()
                if result.events:
                    self._decide(out, self.strategy.update, obs, result.events, self.referee,
                                 self.rng)  # fmt: skip
                if self.strategy.busy and self.strategy.steps == steps:
                    # One more step of the touch being planned (one per tick at most).
                    self._decide(out, self.strategy.continue_planning, obs)
        self.events.extend(out)
        if self._publish is not None:
            try:
                self._publish(self.frame(), out)
            except Exception:  # Publishing never raises into the loop.
                log.exception("publish hook failed")

    def frame(self) -> StateFrame:
        """A frozen picture of the match now (what is published and drawn)."""
        return build_state_frame(
            tick=self.tick_count, physics=self.physics, referee=self.referee, game=self.game,
            scores=self.scores, params=self.params, history_start=self.history.span[0],
            finished=self.finished, body_names=self.body_names,
        )  # fmt: skip

    def _new_game_referee(self, *, first_server: int) -> RefereeState:
        cfg = replace(self.cfg.referee, points_to_win=self.params.points_to_win)
        return build_referee(cfg, first_server=first_server)

    def _parked_ball(self) -> tuple[float, float, float]:
        """Where the ball waits during a dead ball: resting on the net's centre."""
        arena = self.cfg.arena
        return (0.0, 0.0, arena.net.height + arena.ball.radius + 0.002)

    def _drain_commands(self, out: list[Event]) -> None:
        for name, value in self.timeline.take(self.tick_count):
            try:
                new = compute_param_change(self.params, name, value)
            except ValueError as exc:  # Validated on submit; a race leaves it rejected here.
                log.warning("parameter change rejected: %s", exc)
                continue
            old = getattr(self.params, name)
            self.params = new
            if name == "gravity":
                self.physics.set_gravity(bool(value))
            if name == "points_to_win":
                self.referee = replace(
                    self.referee, cfg=replace(self.referee.cfg, points_to_win=int(value))
                )
            self.strategy.update_params(self.params)
            out.append(ParamChangeEvent(time=self.physics.time, name=name, old=old,
                                        new=getattr(new, name)))  # fmt: skip
            if name == "gravity" and old != new.gravity:  # The flight changed: re-plan now.
                self._decide(out, self.strategy.replan, self.physics.observe(), self.referee,
                             self.rng)  # fmt: skip

    def _toss(self, now: float, out: list[Event]) -> None:
        self._serve_state = self.physics.snapshot()
        pos, vel = self.strategy.compute_toss(self.referee.server)
        self.physics.set_ball(pos, vel)
        self.referee, events = begin_serve(self.referee, now)
        out.extend(events)
        self._decide(out, self.strategy.begin_serve, self.physics.observe(), self.referee, self.rng)

    def _decide(self, out: list[Event], method, *args) -> None:
        """Run a strategy decision: open its attempts, emit them, give the arms their plans.

        A failure there is logged and means no attempt.
        """
        try:
            decisions: list[AttemptEvent] = method(*args)
        except Exception:
            log.exception("strategy decision failed")
            decisions = []
        self.attempts.update_started(decisions)
        out.extend(decisions)
        self.driver.update_plans(self.strategy.plans)

    def _after_point(self, now: float, out: list[Event]) -> None:
        out.extend(self.attempts.update_rally_over(now))
        self.strategy.end_rally(self.physics.observe())
        self.driver.update_plans(self.strategy.plans)
        self.next_serve = now + self.cfg.serve_pause
        if self.referee.phase is Phase.GAME_OVER:
            self.scores = (*self.scores, self.referee.score)
            if not self.finished:
                self.game += 1
                self.referee = self._new_game_referee(first_server=int(self.rng.integers(4)))

    def _void(self, now: float, reason: str, out: list[Event]) -> None:
        """Physics blew up: restore the state of the last toss, replay the point."""
        log.warning("physics diverged at t=%.3f s (%s): rally voided", now, reason)
        if self._serve_state is not None:
            self.physics.restore(self._serve_state)
        else:
            self.physics.reset()
        self.physics.data.time = now
        self.physics.set_gravity(self.params.gravity)
        self.physics.set_ball(self._parked_ball())
        self.referee = void_rally(self.referee)
        self.strategy.end_rally(self.physics.observe())
        self.driver.update_plans(self.strategy.plans)
        self.attempts.open = ()
        self.next_serve = now + self.cfg.serve_pause
        out.append(RallyVoidedEvent(time=now, reason=reason))

    # --- snapshots and seeking -----------------------------------------------------------------
    def snapshot(self) -> MatchSnapshot:
        """The whole match now; `restore` continues exactly from it."""
        return MatchSnapshot(
            tick=self.tick_count,
            physics=self.physics.snapshot(),
            referee=self.referee,
            strategy=self.strategy.snapshot(),
            rng=self.rng.bit_generator.state,
            params=self.params,
            game=self.game,
            scores=self.scores,
            next_serve=self.next_serve,
            serve_state=self._serve_state,
            attempts=self.attempts.open,
            n_events=len(self.events),
        )

    def restore(self, snap: MatchSnapshot) -> None:
        """Make `snap` current; events after it are forgotten."""
        self.tick_count = snap.tick
        self.physics.restore(snap.physics)
        self.referee = snap.referee
        self.strategy.restore(snap.strategy)
        self.driver.reset(self.strategy.plans)
        self.rng.bit_generator.state = snap.rng
        self.params = snap.params
        self.strategy.update_params(self.params)
        self.game, self.scores, self.next_serve = snap.game, snap.scores, snap.next_serve
        self._serve_state = snap.serve_state
        self.attempts.open = snap.attempts
        del self.events[snap.n_events :]
        self.timeline.applied = [c for c in self.timeline.applied if c.tick < snap.tick]

    def seek(self, time: float) -> None:
        """Go to sim `time` [s] within the history (paused or running, play continues from there).

        Raises:
            ValueError: if `time` is outside the recorded history (nothing changes).
        """
        if not math.isfinite(time) or time > self.physics.time + 1e-9:
            lo, hi = self.history.span
            raise ValueError(
                f"`time` {time!r} is outside the recorded history [{lo:.3f}, {self.physics.time:.3f}] s"
            )
        frame = self.history.find(time)
        self.timeline.begin_replay(frame.tick)
        self.restore(frame.payload)
        self.history.truncate_after(frame.tick)
        publish, self._publish = self._publish, None
        try:
            while self.physics.time < time - 1e-9 and not self.finished:
                self.advance(self.count_ticks_before(time - 1e-9, at_most=10**6))
        finally:
            self._publish = publish
            self.timeline.end_replay(self.tick_count)
