"""Quiet ticks: the coming ticks of a match in which nothing but physics can happen.

`server.match.Match.advance` steps such ticks in one call of `sim.Physics.step` (stopping at the
first contact event or a control step that failed), so their count must leave out every tick in
which something else could happen: a command, a keyframe, a toss (checked when a tick starts) and
a referee clock running out (checked when it ends).
"""

from __future__ import annotations

import math
from collections.abc import Iterable

_MARGIN = 1e-6
"""Kept from every deadline [s], against the rounding of the time MuJoCo accumulates."""


def compute_quiet_ticks(
    *,
    now: float,
    timestep: float,
    starts: Iterable[float],
    ends: Iterable[float],
    commands: int,
) -> int:
    """How many ticks of one `timestep` [s] from sim time `now` [s] on are quiet (0 or more).

    Args:
        now: Sim time at the start of the first tick [s].
        timestep: Length of one tick [s].
        starts: Times from which something happens at a tick's start (keyframe due, serve due);
            quiet ticks all start before them [s].
        ends: Times after which something happens at a tick's end (a referee clock runs out);
            quiet ticks all end at or before them [s].
        commands: Ticks from the first one until a command is applied.
    """
    horizon = min((*starts, *(t - timestep for t in ends)), default=math.inf)
    if horizon == -math.inf:  # Due already (a first keyframe).
        return 0
    count = commands
    if horizon < math.inf:
        count = min(count, math.floor((horizon - now - _MARGIN) / timestep))
    return max(0, count)
