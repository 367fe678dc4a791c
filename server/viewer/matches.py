"""Which matches are on the Zenoh network, from their ``alive`` liveliness tokens.

Every match process holds ``spikeball/<match_id>/alive`` while it runs; the viewer's dropdown lists
them, and the viewer tells its browsers when the match it shows goes away or comes back.
"""

from __future__ import annotations

import threading
from collections.abc import Callable

import zenoh

from server.wire.keys import ROOT


def match_id_of(key: str) -> str | None:
    """The match id in an ``alive`` key (``spikeball/<id>/alive``), else None."""
    parts = str(key).split("/")
    if len(parts) == 3 and parts[0] == ROOT and parts[2] == "alive":
        return parts[1]
    return None


class MatchDirectory:
    """The live matches; `on_change(match_id, alive)` is called for every appearance and loss."""

    def __init__(self, session: zenoh.Session, on_change: Callable[[str, bool], None]) -> None:
        self._lock = threading.Lock()
        self._alive: set[str] = set()
        self._on_change = on_change
        self._sub = session.liveliness().declare_subscriber(
            f"{ROOT}/*/alive", self._on_sample, history=True
        )

    def _on_sample(self, sample: zenoh.Sample) -> None:
        match_id = match_id_of(str(sample.key_expr))
        if match_id is None:
            return
        alive = sample.kind == zenoh.SampleKind.PUT
        with self._lock:
            changed = (match_id in self._alive) != alive
            if alive:
                self._alive.add(match_id)
            else:
                self._alive.discard(match_id)
        if changed:
            self._on_change(match_id, alive)

    @property
    def alive(self) -> tuple[str, ...]:
        """Ids of the matches alive now, sorted."""
        with self._lock:
            return tuple(sorted(self._alive))

    def close(self) -> None:
        self._sub.undeclare()
