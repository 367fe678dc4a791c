"""Message codecs: the binary pose stream and the JSON messages, with a schema version.

State message (key ``spikeball/<id>/state``), little-endian::

    offset  size     type         field
    0       4        bytes        magic b"SBST"
    4       2        uint16       schema version (SCHEMA_VERSION)
    6       2        uint16       n: number of bodies (the scene's ``bodies``, in order)
    8       8        uint64       sequence number (from 0, +1 per message of this match process)
    16      8        float64      sim time [s]
    24      8        uint64       tick (control steps since the match began)
    32      8        float64      wall clock when sent: Unix time [s] (for latency measurements)
    40      28 n     float32[n,7] per body: x, y, z [m], qw, qx, qy, qz (world frame)
    40+28n  24       float32[6]   ball position x, y, z [m], ball velocity x, y, z [m/s]
"""

from __future__ import annotations

import json
import math
import struct
from dataclasses import dataclass
from typing import Any

import numpy as np

SCHEMA_VERSION = 1
"""Version of every message's layout; bumped on any incompatible change."""

MAGIC = b"SBST"
_HEADER = struct.Struct("<4sHHQdQd")
MAX_JSON_BYTES = 65536
"""Largest JSON message accepted [bytes]."""


@dataclass(frozen=True, kw_only=True)
class StateMessage:
    """A decoded state message."""

    schema: int
    seq: int
    time: float
    """Sim time [s]."""
    tick: int
    sent: float
    """Wall clock when sent, Unix time [s]."""
    poses: np.ndarray
    """Per body (x, y, z, qw, qx, qy, qz), shape (n, 7), float32."""
    ball_pos: np.ndarray
    """Ball centre, shape (3,) [m]."""
    ball_vel: np.ndarray
    """Ball velocity, shape (3,) [m/s]."""


def encode_state(
    *,
    seq: int,
    time: float,
    tick: int,
    body_pos: np.ndarray,
    body_wxyz: np.ndarray,
    ball_pos: np.ndarray,
    ball_vel: np.ndarray,
    sent: float,
) -> bytes:
    """The state message of one frame sent at Unix time `sent` [s] (layout: module docstring)."""
    n = len(body_pos)
    poses = np.empty((n, 7), dtype="<f4")
    poses[:, :3] = body_pos
    poses[:, 3:] = body_wxyz
    ball = np.concatenate([ball_pos, ball_vel]).astype("<f4")
    header = _HEADER.pack(MAGIC, SCHEMA_VERSION, n, seq, time, tick, sent)
    return header + poses.tobytes() + ball.tobytes()


def decode_state(data: bytes) -> StateMessage:
    """Read a state message; ``ValueError`` if it is not one of this schema."""
    if len(data) < _HEADER.size or data[:4] != MAGIC:
        raise ValueError(f"not a state message ({len(data)} bytes, magic {data[:4]!r})")
    magic, schema, n, seq, time, tick, sent = _HEADER.unpack_from(data)
    if schema != SCHEMA_VERSION:
        raise ValueError(f"state schema {schema}, this reader knows {SCHEMA_VERSION}")
    expected = _HEADER.size + 28 * n + 24
    if len(data) != expected:
        raise ValueError(f"state message of {len(data)} bytes, {expected} expected for {n} bodies")
    body = np.frombuffer(data, dtype="<f4", offset=_HEADER.size, count=7 * n).reshape(n, 7)
    ball = np.frombuffer(data, dtype="<f4", offset=_HEADER.size + 28 * n, count=6)
    return StateMessage(schema=schema, seq=seq, time=time, tick=tick, sent=sent, poses=body,
                        ball_pos=ball[:3], ball_vel=ball[3:])  # fmt: skip


def encode_json(obj: Any) -> bytes:
    """Compact JSON (UTF-8) of `obj`; never NaN or infinity."""
    return json.dumps(obj, separators=(",", ":"), allow_nan=False).encode()


def _reject_constant(name: str) -> Any:
    raise ValueError(f"{name} is not allowed")


def decode_json(data: bytes) -> Any:
    """Parse a JSON message; ``ValueError`` naming the problem (size, encoding, syntax, NaN)."""
    if len(data) > MAX_JSON_BYTES:
        raise ValueError(f"message of {len(data)} bytes, at most {MAX_JSON_BYTES} accepted")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"message is not UTF-8 ({exc.reason} at byte {exc.start})") from None
    try:
        return json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as exc:
        raise ValueError(
            f"malformed JSON: {exc.msg} at line {exc.lineno} column {exc.colno}"
        ) from None


def is_finite_number(value: Any) -> bool:
    """A JSON number (not a boolean) that is finite."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
