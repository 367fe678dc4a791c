"""Commands of the ``cmd`` queryable: JSON ``{"op": ...}`` checked field by field before anything
changes. `parse_command` returns a validated `Command` or raises ``ValueError`` naming the problem.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from server.wire.codec import is_finite_number
from sim.params import PARAM_RANGES, MatchParams, compute_param_change

OPS: dict[str, dict[str, str]] = {
    "start": {},
    "pause": {},
    "resume": {},
    "step": {"seconds": "number"},
    "reset": {"seed": "integer?"},
    "seek": {"t": "number"},
    "rewind": {"seconds": "number"},
    "set": {"params": "object"},
}
"""Every op and its fields (``?``: optional)."""

MAX_STEP = 10.0
"""Longest `step` [s]."""


@dataclass(frozen=True, kw_only=True)
class Command:
    """A checked command."""

    op: str
    args: dict[str, Any]


def _check_field(op: str, name: str, kind: str, value: Any) -> None:
    kind = kind.rstrip("?")
    if kind == "number" and not is_finite_number(value):
        raise ValueError(f"`{op}.{name}` must be a finite number, got {value!r}")
    if kind == "integer" and (
        isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < 2**63
    ):
        raise ValueError(f"`{op}.{name}` must be an integer in [0, 2^63), got {value!r}")
    if kind == "object" and not isinstance(value, dict):
        raise ValueError(f"`{op}.{name}` must be an object, got {type(value).__name__}")


def parse_command(data: Any, params: MatchParams) -> Command:
    """The command in JSON value `data`, checked against the current `params` (for ``set``)."""
    if not isinstance(data, dict):
        raise ValueError(
            f'a command is a JSON object like {{"op": "pause"}}, got {type(data).__name__}'
        )
    op = data.get("op")
    if not isinstance(op, str) or op not in OPS:
        raise ValueError(f"unknown op {op!r}; valid: {', '.join(OPS)}")
    fields = OPS[op]
    extra = sorted(set(data) - set(fields) - {"op"})
    if extra:
        allowed = ", ".join(fields) or "none"
        raise ValueError(f"`{op}` takes no field(s) {extra}; fields: {allowed}")
    for name, kind in fields.items():
        if name not in data:
            if not kind.endswith("?"):
                raise ValueError(f"`{op}` needs the field `{name}` ({kind})")
            continue
        _check_field(op, name, kind, data[name])
    args = {k: v for k, v in data.items() if k != "op"}
    if op == "step" and not 0.0 < args["seconds"] <= MAX_STEP:
        raise ValueError(f"`step.seconds` must be in (0, {MAX_STEP}], got {args['seconds']!r}")
    if op == "rewind" and not args["seconds"] > 0.0:
        raise ValueError(f"`rewind.seconds` must be > 0, got {args['seconds']!r}")
    if op == "set":
        changes = args["params"]
        if not changes:
            raise ValueError(f"`set.params` is empty; parameters: {', '.join(PARAM_RANGES)}")
        checked = params
        for name, value in changes.items():
            checked = compute_param_change(checked, name, value)  # Raises naming the parameter.
    return Command(op=op, args=args)


def describe_params(params: MatchParams) -> dict[str, dict[str, Any]]:
    """Every parameter: value, type, allowed range and meaning (the ``params`` queryable)."""
    out = {}
    for name, bounds in PARAM_RANGES.items():
        field = MatchParams.__dataclass_fields__[name]
        kind = "boolean" if bounds is None else "integer" if field.type == "int" else "number"
        out[name] = {
            "value": getattr(params, name),
            "type": kind,
            "range": None if bounds is None else list(bounds),
            "doc": _FIELD_DOCS.get(name, ""),
        }
    return out


_FIELD_DOCS = {
    "ball_speed": "factor on serve and spike speeds",
    "gravity": "gravity on or off (prediction and control follow at once)",
    "pass_probability": "chance that a team's first touch is a pass",
    "aim_noise": "standard deviation of the aim error [m]",
    "realtime_factor": "pacing against the wall clock (1 = real time); 0 = as fast as possible",
    "points_to_win": "points that win a game (won by 2)",
}
