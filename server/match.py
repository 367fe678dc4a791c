"""The match loop: ``tick`` = physics -> referee -> strategy and controllers -> publish hook.

One thread owns everything here. Commands from other threads are queued (`submit`) and drained
at the start of a tick, so a command never runs in the middle of one.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from control.strategy import Strategy, StrategyConfig
from server.attempts import AttemptLog
from sim import ArenaConfig, Physics
from sim.history import History, Keyframe
from sim.params import MatchParams, compute_param_change
from sim.physics import PhysicsSnapshot, StepResult
from sim.referee import (
    Phase,
    RefereeConfig,
    RefereeState,
    begin_serve,
    build_referee,
    update_referee,
    void_rally,
)

log = logging.getLogger(__name__)


@dataclass(frozen=True, kw_only=True)
class MatchConfig:
    """A match: arena, rules, initial parameters, seed, history."""

    seed: int = 0
    """Seed of the match's one random generator."""
    games: int = 1
    """Games to play."""
    params: MatchParams = field(default_factory=MatchParams)
    """Initial live parameters."""
    arena: ArenaConfig = field(default_factory=ArenaConfig)
    """The world."""
    referee: RefereeConfig = field(default_factory=RefereeConfig)
    """Rules (its `points_to_win` is overridden by `params.points_to_win`)."""
    strategy: StrategyConfig = field(default_factory=StrategyConfig)
    """Play and control settings."""
    serve_pause: float = 0.5
    """Dead-ball time between a point (or a service fault) and the next toss [s]."""
    keyframe_interval: float = 0.1
    """Sim time between history keyframes [s]."""
    history_horizon: float = 900.0
    """Sim time of history kept for seeking [s]."""

    def __post_init__(self) -> None:
        if (
            isinstance(self.games, bool)
            or not isinstance(self.games, int)
            or not 1 <= self.games <= 10_000
        ):
            raise ValueError(f"`games` must be an integer in [1, 10000], got {self.games!r}")
        if not 0 <= self.seed < 2**63:
            raise ValueError(f"`seed` must be in [0, 2^63), got {self.seed}")


@dataclass(frozen=True, kw_only=True)
class MatchSnapshot:
    """The whole match at one tick (what a history keyframe holds)."""

    tick: int
    physics: PhysicsSnapshot
    referee: RefereeState
    strategy: Any
    rng: dict
    params: MatchParams
    game: int
    scores: tuple
    next_serve: float
    serve_state: PhysicsSnapshot | None
    attempts: tuple
    n_events: int

    @property
    def nbytes(self) -> int:
        """Memory this snapshot adds [bytes]: the physics state plus its small Python objects.

        Joint plans and the serve state are immutable and shared with neighbouring snapshots,
        so they are not counted per snapshot (`spikeball bench history` measures the process).
        """
        return self.physics.nbytes + 1024


class Match:
    """Plays games of Spikeball deterministically for a seed; seekable back in time."""

    def __init__(
        self,
        cfg: MatchConfig | None = None,
        *,
        publish: Callable[[Match, list[dict]], None] | None = None,
    ):
        self.cfg = cfg or MatchConfig()
        self.physics = Physics(self.cfg.arena)
        self.params = self.cfg.params
        self.rng = np.random.Generator(np.random.PCG64(self.cfg.seed))
        self.strategy = Strategy(self.physics, self.cfg.strategy)
        self.referee = self._new_game_referee(first_server=int(self.rng.integers(4)))
        self.history = History(
            horizon=self.cfg.history_horizon, interval=self.cfg.keyframe_interval
        )
        self.events: list[dict] = []
        """Every event of the timeline so far, in order."""
        self.tick_count = 0
        self.game = 1
        self.scores: tuple = ()
        """Final (red, blue) score of each finished game."""
        self.next_serve = self.cfg.serve_pause
        self._serve_state: PhysicsSnapshot | None = None
        net = self.cfg.arena.net
        self.attempts = AttemptLog(rim_inner=net.radius - net.rim_radius)
        self._commands: list[tuple[str, Any]] = []
        self._publish = publish
        self.physics.set_gravity(self.params.gravity)
        self.strategy.update_params(self.params)
        self.physics.set_ball(self._parked_ball())

    # --- commands ------------------------------------------------------------------------------
    def set_param(self, name: str, value) -> None:
        """Validate now (raises ``ValueError``, nothing changes) and apply at the next tick."""
        compute_param_change(self.params, name, value)
        self._commands.append((name, value))

    @property
    def finished(self) -> bool:
        """All games played."""
        return len(self.scores) >= self.cfg.games

    @property
    def time(self) -> float:
        """Simulation time [s]."""
        return self.physics.time

    # --- the loop ------------------------------------------------------------------------------
    def tick(self) -> list[dict]:
        """Advance one control period; return the events it produced."""
        out: list[dict] = []
        self._drain_commands(out)
        if self.finished:
            return out
        now = self.physics.time
        if self.history.due(now):
            snap = self.snapshot()
            self.history.update(
                Keyframe(tick=self.tick_count, time=now, payload=snap, nbytes=snap.nbytes)
            )
        if self.referee.phase is Phase.DEAD_BALL and now >= self.next_serve - 1e-9:
            self._toss(now, out)
        try:
            result = self.physics.step(
                self.cfg.strategy.substeps, control=self.strategy.compute_torques
            )
        except Exception as exc:  # A controller failure voids the rally like a blow-up.
            log.exception("control step failed")
            result = StepResult(events=(), substeps=0, diverged=f"control failed: {exc}")
        self.tick_count += 1
        now = self.physics.time
        if result.diverged is not None:
            self._void(now, result.diverged, out)
        else:
            self.referee, game_events = update_referee(self.referee, result.events, now)
            out.extend(game_events)
            self.attempts.update(game_events, now, out)
            if game_events and self.referee.phase in (Phase.DEAD_BALL, Phase.GAME_OVER):
                self._after_point(now, out)
            elif self.referee.phase in (Phase.RALLY, Phase.SERVE_FLIGHT, Phase.SERVE_TOSS):
                decisions = self._decide(
                    self.strategy.update, now, result.events, game_events, self.referee, self.rng
                )
                self.attempts.update_started(decisions)
                out.extend(decisions)
        self.events.extend(out)
        if self._publish is not None and out:
            try:
                self._publish(self, out)
            except Exception:  # Publishing never raises into the loop.
                log.exception("publish hook failed")
        return out

    def _new_game_referee(self, *, first_server: int) -> RefereeState:
        cfg = replace(self.cfg.referee, points_to_win=self.params.points_to_win)
        return build_referee(cfg, first_server=first_server)

    def _parked_ball(self) -> tuple[float, float, float]:
        """Where the ball waits during a dead ball: resting on the net's centre."""
        arena = self.cfg.arena
        return (0.0, 0.0, arena.net.height + arena.ball.radius + 0.002)

    def _drain_commands(self, out: list[dict]) -> None:
        for name, value in self._commands:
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
            out.append({"type": "param_change", "time": self.physics.time, "name": name, "old": old,
                        "new": getattr(new, name)})  # fmt: skip
        self._commands.clear()

    def _toss(self, now: float, out: list[dict]) -> None:
        self._serve_state = self.physics.snapshot()
        pos, vel = self.strategy.compute_toss(self.referee.server)
        self.physics.set_ball(pos, vel)
        self.referee, events = begin_serve(self.referee, now)
        out.extend(events)
        decisions = self._decide(self.strategy.begin_serve, now, self.referee, self.rng)
        self.attempts.update_started(decisions)
        out.extend(decisions)

    @staticmethod
    def _decide(method, *args) -> list[dict]:
        """Run a strategy decision; a failure there is logged and means no attempt."""
        try:
            return method(*args)
        except Exception:
            log.exception("strategy decision failed")
            return []

    def _after_point(self, now: float, out: list[dict]) -> None:
        self.attempts.update_rally_over(now, out)
        self.strategy.end_rally(now)
        self.next_serve = now + self.cfg.serve_pause
        if self.referee.phase is Phase.GAME_OVER:
            self.scores = (*self.scores, self.referee.score)
            if not self.finished:
                self.game += 1
                self.referee = self._new_game_referee(first_server=int(self.rng.integers(4)))

    def _void(self, now: float, reason: str, out: list[dict]) -> None:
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
        self.strategy.end_rally(now)
        self.attempts.open = []
        self.next_serve = now + self.cfg.serve_pause
        out.append({"type": "rally_voided", "time": now, "reason": reason})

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
            attempts=tuple(dict(a) for a in self.attempts.open),
            n_events=len(self.events),
        )

    def restore(self, snap: MatchSnapshot) -> None:
        """Make `snap` current; events after it are forgotten."""
        self.tick_count = snap.tick
        self.physics.restore(snap.physics)
        self.referee = snap.referee
        self.strategy.restore(snap.strategy)
        self.rng.bit_generator.state = snap.rng
        self.params = snap.params
        self.strategy.update_params(self.params)
        self.game, self.scores, self.next_serve = snap.game, snap.scores, snap.next_serve
        self._serve_state = snap.serve_state
        self.attempts.open = [dict(a) for a in snap.attempts]
        del self.events[snap.n_events :]
        self._commands.clear()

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
        self.restore(frame.payload)
        self.history.truncate_after(frame.tick)
        publish, self._publish = self._publish, None
        try:
            while self.physics.time < time - 1e-9 and not self.finished:
                self.tick()
        finally:
            self._publish = publish
