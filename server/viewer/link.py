"""The viewer's link to one match over Zenoh: its scene, the latest state and game, its events,
and its ``cmd`` queryable. Callbacks only store what arrives."""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Callable

import zenoh

from server.wire.codec import StateMessage, decode_state
from server.wire.keys import MatchKeys


class NoMatch(RuntimeError):
    """No match answers on a key."""


class MatchLink:
    """Subscriptions to match `match_id`; waits up to `wait` [s] for its scene."""

    def __init__(self, session: zenoh.Session, match_id: str,
                 on_event: Callable[[dict], None], *, wait: float = 60.0) -> None:  # fmt: skip
        self.session, self.keys = session, MatchKeys(match_id)
        self._lock = threading.Lock()
        self._state: StateMessage | None = None
        self._game: dict | None = None
        self._on_event = on_event
        self.fresh = threading.Event()
        """Set when a state or game message arrives (the viewer's loop waits on it)."""
        self.scene: dict = json.loads(self._wait_for(self.keys.scene, wait))
        self._subs = [
            session.declare_subscriber(self.keys.state, self._on_state),
            session.declare_subscriber(self.keys.game, self._on_game),
            session.declare_subscriber(self.keys.events, self._on_events),
        ]
        try:
            self._set_game(json.loads(self.get(self.keys.game)))
        except NoMatch:
            pass  # The game stream fills it in within a second.

    @property
    def state(self) -> StateMessage | None:
        with self._lock:
            return self._state

    @property
    def game(self) -> dict | None:
        with self._lock:
            return self._game

    def get(self, key: str, payload: str | None = None, timeout: float = 5.0) -> bytes:
        """The first reply to a query on `key`; ``NoMatch`` when nobody answers."""
        for reply in self.session.get(key, payload=payload, timeout=timeout):
            if reply.ok is not None:
                return reply.ok.payload.to_bytes()
            error = reply.err
            raise NoMatch(error.payload.to_string() if error is not None else "error")
        raise NoMatch(f"no match answers on {key}")

    def fetch_mesh(self, name: str) -> bytes:
        return self.get(self.keys.mesh(name))

    def command(self, op: dict) -> dict:
        """Send `op` to the match's ``cmd``; its JSON reply, or ``{"ok": False, "error"}``."""
        try:
            reply = json.loads(self.get(self.keys.cmd, json.dumps(op)))
        except NoMatch as exc:
            return {"ok": False, "error": str(exc)}
        if reply.get("ok") and "game" in reply:
            self._set_game(reply["game"])
        return reply

    def _wait_for(self, key: str, seconds: float) -> bytes:
        deadline = time.monotonic() + seconds
        while True:
            try:
                return self.get(key, timeout=2.0)
            except NoMatch:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.2)

    def _on_state(self, sample: zenoh.Sample) -> None:
        message = decode_state(sample.payload.to_bytes())
        with self._lock:
            self._state = message
        self.fresh.set()

    def _on_game(self, sample: zenoh.Sample) -> None:
        self._set_game(json.loads(sample.payload.to_bytes()))

    def _set_game(self, game: dict) -> None:
        with self._lock:
            self._game = game
        self.fresh.set()

    def _on_events(self, sample: zenoh.Sample) -> None:
        self._on_event(json.loads(sample.payload.to_bytes()))

    def close(self) -> None:
        for sub in self._subs:
            sub.undeclare()
        self._subs = []
