"""``spikeball router``: a Zenoh router (zenoh's own router mode) where matches and viewers on
several machines meet."""

from __future__ import annotations

import signal
import sys
import time
from dataclasses import dataclass

from server.wire.session import ZenohConfig, open_session


@dataclass(frozen=True, kw_only=True)
class Router:
    """Run a Zenoh router until Ctrl-C; matches and viewers --connect to it."""

    listen: tuple[str, ...] = ("tcp/127.0.0.1:7448",)
    """Endpoints to listen on (e.g. tcp/0.0.0.0:7448 to serve other machines)."""

    def check(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        ZenohConfig(mode="router", listen=self.listen)


def run_router(cmd: Router) -> int:
    """Route until SIGINT or SIGTERM."""
    try:
        session = open_session(ZenohConfig(mode="router", listen=cmd.listen))
    except RuntimeError as exc:
        print(f"spikeball router: {exc}", file=sys.stderr)
        return 2
    stop = {"now": False}
    signal.signal(signal.SIGINT, lambda *_: stop.update(now=True))
    signal.signal(signal.SIGTERM, lambda *_: stop.update(now=True))
    print(f"router on {', '.join(cmd.listen)}", file=sys.stderr, flush=True)
    try:
        while not stop["now"]:
            time.sleep(0.05)
    finally:
        session.close()
    return 0
