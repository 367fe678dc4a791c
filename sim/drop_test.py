"""Drop tests in the full arena: how high the ball rebounds off the net or a paddle."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from sim.contacts import ContactKind
from sim.physics import Physics


def measure_rebound(
    physics: Physics,
    pos,
    kind: ContactKind,
    *,
    control: Callable[[], np.ndarray] | None = None,
    seconds: float = 3.0,
) -> float:
    """Drop the ball from rest at `pos` in the arena; the peak height of the ball's centre after
    its first bounce off `kind` [m] (``-inf`` when it never leaves that contact).

    `control` drives the arms during the drop (see `Physics.step`).
    """
    physics.set_ball(pos)
    peak, left = -math.inf, False
    for _ in range(round(seconds / physics.model.opt.timestep)):
        result = physics.step(1, control=control)
        for event in result.events:
            if event.kind == kind and not event.begin:
                left = True
            elif event.begin and left:
                return peak
        if left:
            if physics.ball_vel()[2] < 0:
                return peak
            peak = max(peak, float(physics.ball_pos()[2]))
    return peak
