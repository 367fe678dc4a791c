"""Live match parameters: validated, immutable, changed one field at a time."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass


@dataclass(frozen=True, kw_only=True)
class MatchParams:
    """What users may change while a match runs; a change takes effect at the next decision."""

    ball_speed: float = 1.0
    """Factor on serve and spike speeds, 0.25-3."""
    gravity: bool = True
    """Gravity on or off; switching is immediate and prediction follows."""
    pass_probability: float = 0.6
    """Probability that a team's first touch is a pass rather than a spike, 0-1."""
    aim_noise: float = 0.02
    """Standard deviation of the random perturbation of every target point, 0-0.2 [m]."""
    realtime_factor: float = 0.0
    """Pacing against the wall clock (1 = real time); 0 runs as fast as possible; 0-100."""
    points_to_win: int = 21
    """Points that win a game (won by 2), 1-99."""

    def __post_init__(self) -> None:
        for name in PARAM_RANGES:
            check_param(name, getattr(self, name))


PARAM_RANGES: dict[str, tuple[float, float] | None] = {
    "ball_speed": (0.25, 3.0),
    "gravity": None,
    "pass_probability": (0.0, 1.0),
    "aim_noise": (0.0, 0.2),
    "realtime_factor": (0.0, 100.0),
    "points_to_win": (1, 99),
}
"""Allowed range of each numeric parameter (``None``: a boolean)."""


def check_param(name: str, value) -> None:
    """Raise ``ValueError`` naming `name` and its valid range unless `value` fits."""
    if name not in PARAM_RANGES:
        raise ValueError(f"unknown parameter {name!r}; valid: {', '.join(PARAM_RANGES)}")
    bounds = PARAM_RANGES[name]
    if bounds is None:
        if not isinstance(value, bool):
            raise ValueError(f"`{name}` must be true or false, got {value!r}")
        return
    low, high = bounds
    if name == "points_to_win":
        if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
            raise ValueError(f"`{name}` must be an integer in [{low}, {high}], got {value!r}")
        return
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"`{name}` must be a number in [{low}, {high}], got {value!r}")
    if not low <= value <= high:
        raise ValueError(f"`{name}` must be in [{low}, {high}], got {value!r}")


def compute_param_change(params: MatchParams, name: str, value) -> MatchParams:
    """`params` with `name` set to `value`; raises ``ValueError`` (and changes nothing) if invalid."""
    check_param(name, value)
    if name != "gravity" and name != "points_to_win":
        value = float(value)
    return dataclasses.replace(params, **{name: value})
