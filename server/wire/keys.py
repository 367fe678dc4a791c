"""Zenoh key expressions of a match: everything under ``spikeball/<match_id>/``."""

from __future__ import annotations

import re
from dataclasses import dataclass

ROOT = "spikeball"
"""First chunk of every key."""

_ID = re.compile(r"^[A-Za-z0-9_.-]{1,64}$")


def check_match_id(match_id: str) -> str:
    """Return `match_id` if it is one valid key chunk, else raise ``ValueError`` saying why."""
    if not isinstance(match_id, str) or not _ID.match(match_id):
        raise ValueError(
            f"`match_id` must be 1-64 characters of letters, digits, '_', '.' or '-', "
            f"got {match_id!r}"
        )
    return match_id


@dataclass(frozen=True)
class MatchKeys:
    """The keys of match `match_id`."""

    match_id: str = "default"

    def __post_init__(self) -> None:
        check_match_id(self.match_id)

    @property
    def prefix(self) -> str:
        return f"{ROOT}/{self.match_id}"

    @property
    def state(self) -> str:
        """Pose stream (binary, see `server.wire.codec.encode_state`)."""
        return f"{self.prefix}/state"

    @property
    def game(self) -> str:
        """Game state (JSON), on every change and at least once a second; also queryable."""
        return f"{self.prefix}/game"

    @property
    def events(self) -> str:
        """Match events (JSON), one message per event."""
        return f"{self.prefix}/events"

    @property
    def scene(self) -> str:
        """Queryable: the static scene (JSON)."""
        return f"{self.prefix}/scene"

    def mesh(self, name: str) -> str:
        """Queryable: the bytes of mesh `name` (as named in the scene)."""
        return f"{self.prefix}/scene/mesh/{name}"

    @property
    def meshes(self) -> str:
        """Key expression of every mesh queryable."""
        return f"{self.prefix}/scene/mesh/**"

    @property
    def params(self) -> str:
        """Queryable: the live parameters with their ranges (JSON)."""
        return f"{self.prefix}/params"

    @property
    def cmd(self) -> str:
        """Queryable: commands (JSON ``{"op": ...}``), each answered with a JSON reply."""
        return f"{self.prefix}/cmd"

    @property
    def alive(self) -> str:
        """Liveliness token while the match runs."""
        return f"{self.prefix}/alive"
