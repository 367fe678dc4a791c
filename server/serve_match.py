"""``spikeball match``: one match as a Zenoh participant until stopped (SIGINT or SIGTERM)."""

from __future__ import annotations

import signal
import sys
from dataclasses import dataclass

import tyro

from server.run import MatchOptions
from server.wire.keys import MatchKeys
from server.wire.session import DEFAULT_ENDPOINT, ZenohConfig, open_session


@dataclass(frozen=True, kw_only=True)
class ServeMatch(MatchOptions):
    """Run a match as a Zenoh service (state, game, events, scene, params, cmd, alive)."""

    realtime_factor: float = 1.0
    """Pacing (1 = real time); 0 runs as fast as possible; 0-100."""
    match_id: str = "default"
    """The <match_id> of every key: spikeball/<match_id>/..."""
    paused: bool = False
    """Wait for a start command before playing."""
    rate: float = 60.0
    """Pose stream rate [Hz]."""
    listen: tuple[str, ...] = (DEFAULT_ENDPOINT,)
    """Zenoh endpoints to listen on."""
    connect: tyro.conf.UseAppendAction[tuple[str, ...]] = ()
    """Zenoh routers or peers to connect to (e.g. tcp/10.0.0.5:7447)."""
    mode: str = "peer"
    """Zenoh mode: peer, or client to go through a router (spikeball router) for everything."""

    def check(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        super().check()
        self.service_config()
        self.zenoh_config()

    def service_config(self):
        from server.service import ServiceConfig

        return ServiceConfig(match_id=self.match_id, rate=self.rate, paused=self.paused)

    def zenoh_config(self) -> ZenohConfig:
        return ZenohConfig(mode=self.mode, listen=self.listen, connect=self.connect)


def run_serve_match(cmd: ServeMatch) -> int:
    """Serve the match until SIGINT or SIGTERM; close the session on the way out."""
    from server.service import MatchService

    try:
        session = open_session(cmd.zenoh_config())
    except RuntimeError as exc:
        print(f"spikeball match: {exc}", file=sys.stderr)
        return 2
    service = None
    try:
        service = MatchService(session, cmd.match_config(), cmd.service_config())

        def _stop(signum, frame) -> None:
            service.stop = True

        signal.signal(signal.SIGINT, _stop)
        signal.signal(signal.SIGTERM, _stop)
        where = ", ".join(cmd.listen) or "no listening endpoint"
        print(f"match {MatchKeys(cmd.match_id).prefix}/* on {where}", file=sys.stderr, flush=True)
        service.run()
    finally:
        if service is not None:
            service.close()
        session.close()
    return 0
