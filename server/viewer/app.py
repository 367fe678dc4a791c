"""``spikeball view``: the browser viewer, a viser app that knows only the Zenoh protocol.

It draws the arena from the match's ``scene`` and its ``state`` stream, shows the ``game`` state
and the ``events`` in words, and turns every control into a ``cmd`` query (`server.viewer.viewer`).
"""

from __future__ import annotations

import signal
import socket
import sys
import threading
from dataclasses import dataclass

import viser

from server.viewer.link import NoMatch
from server.viewer.viewer import Viewer
from server.wire.keys import MatchKeys
from server.wire.session import DEFAULT_ENDPOINT, ZenohConfig, open_session


@dataclass(frozen=True, kw_only=True)
class View:
    """Watch and steer a match in the browser (prints the URL to open)."""

    match_id: str = "default"
    """The match to show."""
    connect: tuple[str, ...] = (DEFAULT_ENDPOINT,)
    """Zenoh endpoints of the match (or of a router)."""
    mode: str = "peer"
    """Zenoh mode: peer, or client through a router."""
    host: str = "127.0.0.1"
    """Interface the web server binds (0.0.0.0 to serve other machines)."""
    port: int = 8080
    """Web server port."""
    export_seconds: float = 120.0
    """How much of the game the export button saves as a .viser recording [s]; 1-900."""
    stats_every: float = 0.0
    """Print the stream figures (updates/s, publish-to-sent delay, browsers) on stderr every this
    many seconds; 0: never."""

    def check(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        MatchKeys(self.match_id)
        ZenohConfig(mode=self.mode, connect=self.connect)
        if isinstance(self.port, bool) or not 1 <= self.port <= 65535:
            raise ValueError(f"`port` must be in [1, 65535], got {self.port!r}")
        if not 1.0 <= self.export_seconds <= 900.0:
            raise ValueError(f"`export_seconds` must be in [1, 900], got {self.export_seconds!r}")
        if not 0.0 <= self.stats_every <= 3600.0:
            raise ValueError(f"`stats_every` must be in [0, 3600], got {self.stats_every!r}")


def check_port_free(host: str, port: int) -> None:
    """Raise ``RuntimeError`` if `host`:`port` cannot be bound (viser would move to another)."""
    with socket.socket() as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind((host, port))
        except OSError as exc:
            raise RuntimeError(f"cannot serve on {host}:{port}: {exc.strerror}") from None


def run_view(cmd: View) -> int:
    """Serve the viewer until Ctrl-C."""
    try:
        check_port_free(cmd.host, cmd.port)
        session = open_session(ZenohConfig(mode=cmd.mode, connect=cmd.connect))
    except RuntimeError as exc:
        print(f"spikeball view: {exc}", file=sys.stderr)
        return 2
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    server = viewer = None
    try:
        server = viser.ViserServer(host=cmd.host, port=cmd.port, verbose=False)
        try:
            viewer = Viewer(
                session,
                cmd.match_id,
                server,
                export_seconds=cmd.export_seconds,
                stats_every=cmd.stats_every,
            )
        except NoMatch as exc:
            print(f"spikeball view: {exc}", file=sys.stderr)
            return 1
        print(f"open http://{cmd.host}:{cmd.port}", flush=True)
        viewer.run(stop)
    finally:
        if viewer is not None:
            viewer.close()
        if server is not None:
            server.stop()
        session.close()
    return 0
