"""Every event a match emits: frozen dataclasses with ``type`` and sim ``time``, one JSON form.

Enums: `ContactKind`, `Intent`, `Aim` and (from `sim.constants`) `Team`.

An event is never changed after it is emitted. `to_dict` gives the JSON object documented in the
README's event table (fields in declaration order, optional fields left out when ``None``, enums as
their string values, vectors as lists); `event_from_dict` reads it back.
"""

from __future__ import annotations

import dataclasses
import enum
import typing
from dataclasses import dataclass
from typing import Any, ClassVar

from sim.constants import Team


class ContactKind(enum.IntEnum):
    """What the ball touched."""

    NET = 1
    """The net surface."""
    RIM = 2
    """The rim or a leg of the set (its frame)."""
    PADDLE = 3
    """A robot's paddle."""
    ROBOT = 4
    """Any other body of a robot (links, base)."""
    GROUND = 5
    """The ground."""


class Intent(enum.Enum):
    """What a touch is meant to do."""

    SERVE = "serve"
    """Put the tossed ball onto the net, clear of the rim."""
    PASS = "pass"
    """Set the ball up for the partner."""
    SPIKE = "spike"
    """Return the ball onto the net."""


class Aim(enum.Enum):
    """What a spike (or serve) is meant to do to the other team."""

    FEED = "feed"
    """Be returned: its net rebound is aimed through an opponent's hitting zone."""
    KILL = "kill"
    """Not be returned: its net rebound is aimed away from both opponents."""


Vec3 = tuple[float, float, float]


@dataclass(frozen=True, kw_only=True)
class _Event:
    type: ClassVar[str]
    time: float
    """Simulation time of the event [s]."""

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of this event (``type`` first, then ``time`` and the fields)."""
        out: dict[str, Any] = {"type": self.type}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if value is None and f.default is None:
                continue
            out[f.name] = _to_json(value)
        return out


def _to_json(value):
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, tuple):
        return [_to_json(v) for v in value]
    return value


@dataclass(frozen=True, kw_only=True)
class ServeEvent(_Event):
    """The ball is tossed for a serve."""

    type: ClassVar[str] = "serve"
    server: int
    receiver: int
    attempt: int
    """1 or 2."""


@dataclass(frozen=True, kw_only=True)
class AttemptEvent(_Event):
    """A robot is sent to play the ball."""

    type: ClassVar[str] = "attempt"
    robot: int
    intent: Intent
    intercept: Vec3
    """Predicted ball centre at contact [m]."""
    t_hit: float
    """Planned contact time [s]."""
    target: Vec3
    """Where the strike sends the ball [m]."""
    aim: Aim | None = None
    """A spike's or serve's purpose: ``feed`` or ``kill`` (``None`` for a pass)."""


@dataclass(frozen=True, kw_only=True)
class TouchEvent(_Event):
    """A robot touched the ball (any of its bodies)."""

    type: ClassVar[str] = "touch"
    robot: int
    team: Team
    touch: int
    """Number of the touch in the possession."""
    intent: Intent | None = None
    """The intent of the attempt it belongs to (``None``: no robot was sent)."""
    target: Vec3 | None = None
    """That attempt's target [m]."""


@dataclass(frozen=True, kw_only=True)
class NetEvent(_Event):
    """The ball landed on the net surface."""

    type: ClassVar[str] = "net"
    pos: Vec3
    """Ball centre at contact [m]."""


@dataclass(frozen=True, kw_only=True)
class RimEvent(_Event):
    """The ball touched the rim or a leg."""

    type: ClassVar[str] = "rim"
    pos: Vec3
    """Ball centre at contact [m]."""


@dataclass(frozen=True, kw_only=True)
class GroundEvent(_Event):
    """The ball touched the ground."""

    type: ClassVar[str] = "ground"
    pos: Vec3
    """Ball centre at contact [m]."""


@dataclass(frozen=True, kw_only=True)
class AttemptResultEvent(_Event):
    """How an attempt ended."""

    type: ClassVar[str] = "attempt_result"
    robot: int
    intent: Intent
    touched: bool
    """The robot touched the ball."""
    success: bool
    """It touched it and the next contact was the net inside the rim (spike, serve) or the
    partner (pass)."""


@dataclass(frozen=True, kw_only=True)
class FaultEvent(_Event):
    """A team broke a rule."""

    type: ClassVar[str] = "fault"
    team: Team
    reason: str
    attempt: int | None = None
    """Serve attempt (1 or 2) of a service fault, else ``None``."""


@dataclass(frozen=True, kw_only=True)
class PointEvent(_Event):
    """A team won a point."""

    type: ClassVar[str] = "point"
    team: Team
    reason: str
    score: tuple[int, int]
    """(red, blue) after the point."""


@dataclass(frozen=True, kw_only=True)
class GameOverEvent(_Event):
    """A team won the game."""

    type: ClassVar[str] = "game_over"
    winner: Team
    score: tuple[int, int]
    """Final (red, blue)."""


@dataclass(frozen=True, kw_only=True)
class ParamChangeEvent(_Event):
    """A live parameter changed."""

    type: ClassVar[str] = "param_change"
    name: str
    old: float | bool | int
    new: float | bool | int


@dataclass(frozen=True, kw_only=True)
class RallyVoidedEvent(_Event):
    """The physics diverged (or control failed): the point is replayed."""

    type: ClassVar[str] = "rally_voided"
    reason: str


Event = (
    ServeEvent
    | AttemptEvent
    | TouchEvent
    | NetEvent
    | RimEvent
    | GroundEvent
    | AttemptResultEvent
    | FaultEvent
    | PointEvent
    | GameOverEvent
    | ParamChangeEvent
    | RallyVoidedEvent
)
"""Any event of a match."""

EVENT_TYPES: dict[str, type[_Event]] = {cls.type: cls for cls in typing.get_args(Event)}
"""Event class of each JSON ``type``."""

_ENUMS: dict[str, type[enum.Enum]] = {
    "intent": Intent,
    "team": Team,
    "winner": Team,
    "aim": Aim,
}


def event_from_dict(data: dict[str, Any]) -> Event:
    """The event whose JSON object is `data` (the inverse of ``to_dict``).

    Raises:
        ValueError: if `data` has an unknown ``type`` or lacks or adds fields.
    """
    kind = data.get("type")
    if kind not in EVENT_TYPES:
        raise ValueError(f"unknown event type {kind!r}; valid: {', '.join(EVENT_TYPES)}")
    cls = EVENT_TYPES[kind]
    names = {f.name for f in dataclasses.fields(cls)}
    extra = set(data) - names - {"type"}
    if extra:
        raise ValueError(f"event {kind!r} has no field(s) {sorted(extra)}; fields: {sorted(names)}")
    values: dict[str, Any] = {}
    for name, value in data.items():
        if name == "type":
            continue
        if name in _ENUMS and value is not None:
            value = _ENUMS[name](value)
        elif isinstance(value, list):
            value = tuple(value)
        values[name] = value
    try:
        return cls(**values)  # type: ignore[return-value]
    except TypeError as exc:
        raise ValueError(f"event {kind!r}: {exc}") from None


__all__ = [
    "EVENT_TYPES",
    "Aim",
    "AttemptEvent",
    "AttemptResultEvent",
    "ContactKind",
    "Event",
    "FaultEvent",
    "GameOverEvent",
    "GroundEvent",
    "Intent",
    "NetEvent",
    "ParamChangeEvent",
    "PointEvent",
    "RallyVoidedEvent",
    "RimEvent",
    "ServeEvent",
    "Team",
    "TouchEvent",
    "event_from_dict",
]
