"""``spikeball watch``: a match's game state, events and pose rate, for people and scripts."""

from __future__ import annotations

import json
import queue
import signal
import sys
import time
from dataclasses import dataclass

from server.wire.codec import decode_state
from server.wire.keys import ROOT, check_match_id
from server.wire.session import DEFAULT_ENDPOINT, ZenohConfig, open_session
from server.wire.words import describe_event, describe_game


@dataclass(frozen=True, kw_only=True)
class Watch:
    """Print a match's game state, events and measured pose rate (Ctrl-C to stop)."""

    match_id: str = "default"
    """The match to watch; * for every match on the network."""
    connect: tuple[str, ...] = (DEFAULT_ENDPOINT,)
    """Zenoh endpoints to connect to."""
    mode: str = "peer"
    """Zenoh mode: peer, or client to go through a router (spikeball router) for everything."""
    json: bool = False
    """One JSON object per line: {"kind": "game" | "event" | "rate", ...}."""
    seconds: float = 0.0
    """Stop after this many seconds (0: until Ctrl-C)."""

    def check(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        if self.match_id != "*":
            check_match_id(self.match_id)
        ZenohConfig(mode=self.mode, connect=self.connect)
        if not 0.0 <= self.seconds <= 1e6:
            raise ValueError(f"`seconds` must be in [0, 1e6], got {self.seconds!r}")


_BOARD = ("running", "finished", "game", "score", "server", "possession", "touches", "phase")
"""Fields of a game message whose change is printed."""


def run_watch(cmd: Watch) -> int:
    """Subscribe and print until stopped."""
    try:
        session = open_session(ZenohConfig(mode=cmd.mode, connect=cmd.connect))
    except RuntimeError as exc:
        print(f"spikeball watch: {exc}", file=sys.stderr)
        return 2
    lines: queue.SimpleQueue = queue.SimpleQueue()
    counts: dict[str, int] = {}
    prefix = f"{ROOT}/{cmd.match_id}"

    def on_state(sample) -> None:
        match_id = str(sample.key_expr).split("/")[1]
        decode_state(sample.payload.to_bytes())
        counts[match_id] = counts.get(match_id, 0) + 1

    def on_json(kind: str):
        def callback(sample) -> None:
            lines.put((kind, json.loads(sample.payload.to_bytes())))

        return callback

    subs = [
        session.declare_subscriber(f"{prefix}/state", on_state),
        session.declare_subscriber(f"{prefix}/game", on_json("game")),
        session.declare_subscriber(f"{prefix}/events", on_json("event")),
    ]
    stop = {"now": False}
    signal.signal(signal.SIGINT, lambda *_: stop.update(now=True))
    signal.signal(signal.SIGTERM, lambda *_: stop.update(now=True))
    start = last = time.monotonic()
    shown: dict[str, tuple] = {}
    try:
        while not stop["now"] and (cmd.seconds <= 0 or time.monotonic() - start < cmd.seconds):
            try:
                kind, data = lines.get(timeout=0.1)
            except queue.Empty:
                kind, data = None, None
            if kind == "game":
                board = tuple(data[k] for k in _BOARD)
                if cmd.json:
                    print(json.dumps({"kind": "game", **data}), flush=True)
                elif shown.get(data["match_id"]) != board:  # Scoreboard changes only.
                    print(describe_game(data), flush=True)
                    shown[data["match_id"]] = board
            elif kind == "event":
                words = describe_event(data)
                if cmd.json:
                    print(json.dumps({"kind": "event", **data}), flush=True)
                elif words is not None:
                    print(f"  t={data['time']:.2f} s  {words}", flush=True)
            now = time.monotonic()
            if now - last >= 1.0:
                rates = {k: round(v / (now - last), 1) for k, v in counts.items()}
                counts.clear()
                last = now
                if cmd.json:
                    print(json.dumps({"kind": "rate", "state_per_s": rates}), flush=True)
                else:
                    print(f"pose stream: {rates or 'no messages'} per second", flush=True)
    except BrokenPipeError:  # The reader went away (e.g. `| head`): not an error.
        sys.stderr.close()
    finally:
        for sub in subs:
            sub.undeclare()
        session.close()
    return 0
