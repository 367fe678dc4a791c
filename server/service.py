"""The match as a Zenoh service: one thread plays, publishes and answers queries.

Every loop turn: answer pending queries (commands, game, params, scene, meshes), play one tick
when running (paced by the real-time factor), put the match's events, and put the pose stream at
its wall-clock rate (whenever sim time moved, and once after every pause, seek or reset) and the
game state on every change and at least once a second. Queries arrive through Zenoh's own
channels and are drained here, so no Python thread but this one touches the match.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, replace
from typing import Any

import zenoh

from server.commands import Command, describe_params, parse_command
from server.match import Match
from server.match_config import MatchConfig
from server.pacing import Pacer
from server.scene import build_scene, read_mesh
from server.wire.codec import SCHEMA_VERSION, decode_json, encode_json, encode_state
from server.wire.keys import MatchKeys
from sim.events import Event

log = logging.getLogger(__name__)

_MAX_QUERIES = 64
"""Queries answered per loop turn at most (a flood never stalls play)."""
_MAX_LEAD = 0.02
"""Longest lead of the match over the wall clock before the loop sleeps [s] (slow state rates)."""
_MAX_BURST = 20
"""Most ticks played in one loop turn (`Match.advance`), between two looks at the queries and
the state stream."""


@dataclass(frozen=True, kw_only=True)
class ServiceConfig:
    """How the match is served."""

    match_id: str = "default"
    """The ``<match_id>`` chunk of every key."""
    rate: float = 60.0
    """Pose stream rate [Hz] (wall clock)."""
    paused: bool = False
    """Wait for a ``start`` command before playing."""

    def __post_init__(self) -> None:
        MatchKeys(self.match_id)
        if not 1.0 <= self.rate <= 1000.0:
            raise ValueError(f"`rate` must be in [1, 1000] Hz, got {self.rate!r}")


class MatchService:
    """Serves one match (and the ones `start`/`reset` begin after it) on `session`."""

    def __init__(self, session: zenoh.Session, match_cfg: MatchConfig, cfg: ServiceConfig) -> None:
        self.session, self.cfg, self.match_cfg = session, cfg, match_cfg
        self.keys = keys = MatchKeys(cfg.match_id)
        self.match = Match(match_cfg)
        self.running = not cfg.paused
        self.seq = 0
        self.stop = False
        """Set to end `run` (a signal handler may set it)."""
        self._pacer = Pacer()
        self._tick_seconds = self.match.physics.model.opt.timestep * match_cfg.substeps
        """Sim time of one tick [s] (the same for every match this service starts)."""
        self._lead = min(_MAX_LEAD, 1.0 / cfg.rate)
        """How far the match runs ahead of the wall clock before the loop sleeps [s]: a state
        period, so that the loop plays the ticks of one period in a burst and then sleeps until
        the next state message is due (a thread that sleeps and wakes for every few ticks costs
        about twice the CPU per sim second here, see `spikeball bench zenoh`)."""
        self._scene = encode_json(build_scene(self.match.physics.model, match_id=cfg.match_id))
        drop = zenoh.CongestionControl.DROP
        self._pub_state = session.declare_publisher(
            keys.state, congestion_control=drop, priority=zenoh.Priority.DATA_HIGH
        )
        self._pub_game = session.declare_publisher(keys.game, congestion_control=drop)
        self._pub_events = session.declare_publisher(keys.events, congestion_control=drop)
        self._queryables = [
            (session.declare_queryable(keys.cmd), self._answer_cmd),
            (session.declare_queryable(keys.game), self._answer_game),
            (session.declare_queryable(keys.params), self._answer_params),
            (session.declare_queryable(keys.scene), lambda q: self._scene),
            (session.declare_queryable(keys.meshes), self._answer_mesh),
        ]
        self._token = session.liveliness().declare_token(keys.alive)
        self._state_due = 0.0
        self._game_due = 0.0
        self._state_dirty = True
        self._game_dirty = True
        self._last_state_time = -1.0
        self.publish_seconds = 0.0
        """Wall time spent encoding and putting messages [s] (for `spikeball bench zenoh`)."""

    # --- the loop ------------------------------------------------------------------------------
    def run(self, *, until_sim_time: float | None = None) -> None:
        """Serve until `stop` is set (or sim time reaches `until_sim_time`)."""
        while not self.stop:
            self.update()
            if until_sim_time is not None and self.match.time >= until_sim_time:
                break

    def update(self) -> None:
        """One loop turn: queries, a tick when running, publishing."""
        self._serve_queries()
        match = self.match
        if self.running and not match.finished:
            factor = match.params.realtime_factor
            n = 1
            if not match.strategy.busy:  # Planning steps get a loop turn each (see `advance`).
                n = self._pacer.count_ticks(match.time, factor, tick=self._tick_seconds,
                                            lead=self._lead, at_most=_MAX_BURST)  # fmt: skip
            events = match.advance(n, stop_when_planning=True) if n > 1 else match.tick()
            if events:
                self._publish_events(events)
            self._pacer.update(match.time, factor, min_sleep=self._lead,
                               wake_in=self._state_due - time.monotonic())  # fmt: skip
        else:
            time.sleep(0.002)
        now = time.monotonic()
        if now >= self._state_due and (self._state_dirty or match.time != self._last_state_time):
            self._publish_state()
            period = 1.0 / self.cfg.rate
            self._state_due += period  # A fixed schedule: a late message does not shift the next.
            if self._state_due < now - period:
                self._state_due = now + period  # Far behind (a stall): start afresh.
        if self._game_dirty or now >= self._game_due:
            self._publish_game()

    def close(self) -> None:
        """Undeclare everything (the session stays open: its owner closes it)."""
        for queryable, _ in self._queryables:
            queryable.undeclare()
        for pub in (self._pub_state, self._pub_game, self._pub_events):
            pub.undeclare()
        self._token.undeclare()

    # --- publishing ----------------------------------------------------------------------------
    def _publish_state(self) -> None:
        t0 = time.perf_counter()
        frame = self.match.frame()
        self._pub_state.put(encode_state(
            seq=self.seq, time=frame.time, tick=frame.tick, body_pos=frame.body_pos,
            body_wxyz=frame.body_wxyz, ball_pos=frame.ball_pos, ball_vel=frame.ball_vel,
            sent=time.time(),
        ))  # fmt: skip
        self.seq += 1
        self._last_state_time = frame.time
        self._state_dirty = False
        self.publish_seconds += time.perf_counter() - t0

    def game_state(self) -> dict[str, Any]:
        """The ``game`` JSON object."""
        frame, match = self.match.frame(), self.match
        return {
            "schema": SCHEMA_VERSION,
            "match_id": self.cfg.match_id,
            "seed": match.cfg.seed,
            "time": frame.time,
            "tick": frame.tick,
            "running": self.running and not frame.finished,
            "realtime_factor": frame.params.realtime_factor,
            "phase": frame.phase,
            "game": frame.game,
            "score": list(frame.score),
            "games_won": list(frame.games_won),
            "games": match.cfg.games,
            "finished": frame.finished,
            "server": frame.server,
            "receiver": frame.receiver,
            "possession": frame.possession.value,
            "touches": frame.touches,
            "params": {k: getattr(frame.params, k) for k in frame.params.__dataclass_fields__},
            "history": list(frame.history_span),
        }

    def _publish_game(self) -> None:
        t0 = time.perf_counter()
        self._pub_game.put(encode_json(self.game_state()))
        self._game_dirty = False
        self._game_due = time.monotonic() + 1.0
        self.publish_seconds += time.perf_counter() - t0

    def _publish_events(self, events: list[Event]) -> None:
        t0 = time.perf_counter()
        for event in events:
            self._pub_events.put(encode_json(event.to_dict()))
        self._game_dirty = True
        self.publish_seconds += time.perf_counter() - t0

    # --- queries -------------------------------------------------------------------------------
    def _serve_queries(self) -> None:
        for queryable, answer in self._queryables:
            for _ in range(_MAX_QUERIES):
                query = queryable.try_recv()
                if query is None:
                    break
                with query:
                    try:
                        payload = answer(query)
                    except Exception as exc:  # A query never breaks the loop.
                        log.exception("query failed")
                        payload = encode_json({"ok": False, "error": f"internal error: {exc}"})
                    try:
                        query.reply(query.key_expr, payload)
                    except Exception:
                        log.exception("reply failed")

    def _answer_game(self, query) -> bytes:
        return encode_json(self.game_state())

    def _answer_params(self, query) -> bytes:
        return encode_json({"schema": SCHEMA_VERSION, "params": describe_params(self.match.params)})

    def _answer_mesh(self, query) -> bytes:
        name = str(query.key_expr)[len(self.keys.prefix + "/scene/mesh/") :]
        return read_mesh(name)

    def _answer_cmd(self, query) -> bytes:
        raw = query.payload.to_bytes() if query.payload is not None else b""
        try:
            cmd = parse_command(decode_json(raw), self.match.params)
            self._apply(cmd)
        except ValueError as exc:
            return encode_json({"ok": False, "error": str(exc)})
        return encode_json({"ok": True, "game": self.game_state()})

    def _apply(self, cmd: Command) -> None:
        """Apply a checked command (``ValueError`` when it cannot be, nothing changed)."""
        match, op, args = self.match, cmd.op, cmd.args
        if op == "start":
            if match.finished:
                self._new_match(match.cfg.seed + 1)
            self.running = True
        elif op == "pause":
            self.running = False
        elif op == "resume":
            self.running = True
        elif op == "step":
            end = match.time + args["seconds"]
            while match.time < end - 1e-9 and not match.finished:
                events = match.tick()
                if events:
                    self._publish_events(events)
        elif op == "reset":
            self._new_match(args.get("seed", match.cfg.seed))
        elif op == "seek":
            match.seek(args["t"])
        elif op == "rewind":
            lo, _ = match.history.span
            match.seek(max(lo, match.time - args["seconds"]))
        elif op == "set":
            for name, value in args["params"].items():
                match.set_param(name, value)
            events = match.apply_pending()
            if events:
                self._publish_events(events)
        self._state_dirty = self._game_dirty = True
        self._pacer = Pacer()  # Pacing restarts from the new state.

    def _new_match(self, seed: int) -> None:
        self.match = Match(replace(self.match_cfg, seed=seed))
