"""The Zenoh session: loopback by default, routers or peers elsewhere a config field away."""

from __future__ import annotations

import json
import socket
import time
from dataclasses import dataclass

import zenoh

DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"
"""Where a match listens by default."""


@dataclass(frozen=True, kw_only=True)
class ZenohConfig:
    """How a process joins the Zenoh network."""

    mode: str = "peer"
    """``peer``, ``client`` or ``router``."""
    listen: tuple[str, ...] = ()
    """Endpoints to listen on (e.g. ``tcp/127.0.0.1:7447``); none: no listening socket."""
    connect: tuple[str, ...] = ()
    """Endpoints of routers or peers to connect to."""

    def __post_init__(self) -> None:
        if self.mode not in ("peer", "client", "router"):
            raise ValueError(f"`mode` must be peer, client or router, got {self.mode!r}")
        if self.mode == "client" and (self.listen or not self.connect):
            raise ValueError("`mode` client needs --connect endpoints and no --listen")
        for name in ("listen", "connect"):
            for endpoint in getattr(self, name):
                if not isinstance(endpoint, str) or "/" not in endpoint:
                    raise ValueError(
                        f"`{name}` endpoints look like tcp/127.0.0.1:7447, got {endpoint!r}"
                    )


def build_zenoh_config(cfg: ZenohConfig) -> zenoh.Config:
    """The zenoh config of `cfg`: multicast scouting and shared memory off, explicit endpoints."""
    c = zenoh.Config()
    c.insert_json5("mode", json.dumps(cfg.mode))
    c.insert_json5("listen/endpoints", json.dumps(list(cfg.listen)))
    c.insert_json5("connect/endpoints", json.dumps(list(cfg.connect)))
    c.insert_json5("scouting/multicast/enabled", "false")
    c.insert_json5("transport/shared_memory/enabled", "false")
    if cfg.mode == "peer":
        c.insert_json5("scouting/delay", "100")
    return c


def open_session(cfg: ZenohConfig, *, wait: float = 10.0) -> zenoh.Session:
    """Open a session; a taken port or unreachable endpoint is a ``RuntimeError`` saying which.

    A client whose router is not up yet retries for `wait` [s].
    """
    deadline = time.monotonic() + wait
    while True:
        try:
            return zenoh.open(build_zenoh_config(cfg))
        except zenoh.ZError as exc:
            text = str(exc).split(" at ")[0]
            if "Unable to connect" in text and time.monotonic() < deadline:
                time.sleep(0.2)
                continue
            if "Address already in use" in text:
                where = ", ".join(cfg.listen)
                raise RuntimeError(f"cannot listen on {where}: the port is taken") from None
            where = ", ".join(cfg.listen + cfg.connect) or "no endpoint"
            raise RuntimeError(f"cannot open the Zenoh session ({where}): {text}") from None


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port nobody listens on at `host` now (for tests, benchmarks and private servers)."""
    with socket.socket() as s:
        s.bind((host, 0))
        return s.getsockname()[1]
