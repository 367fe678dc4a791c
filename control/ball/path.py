"""The predicted ball path as a record: ballistic arcs, the contacts between them, why it ends.

`control.ball.flight.compute_flight` builds these; everything downstream (intercepts, strikes,
touches) only reads them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim import ContactKind


@dataclass(frozen=True, kw_only=True, eq=False)
class Arc:
    """One ballistic piece of the path, on ``[t0, t1]``."""

    t0: float
    """Start time [s]."""
    t1: float
    """End time [s]."""
    pos: np.ndarray
    """Ball centre at `t0`, shape (3,) [m]."""
    vel: np.ndarray
    """Ball velocity at `t0`, shape (3,) [m/s]."""
    angvel: np.ndarray
    """Ball spin (constant in flight), shape (3,) [rad/s]."""
    g: np.ndarray
    """Gravity vector, shape (3,) [m/s^2]."""
    dt: float
    """Timestep of the discrete-flight correction [s]."""

    def __post_init__(self) -> None:
        # `position`'s coefficients, computed once.
        object.__setattr__(self, "_u", self.vel + 0.5 * self.dt * self.g)
        object.__setattr__(self, "_half_g", 0.5 * self.g)

    @property
    def u(self) -> np.ndarray:
        """Velocity of the parabola through the grid points, ``vel + g dt/2`` [m/s]."""
        return self._u.copy()  # type: ignore[attr-defined]

    def position(self, t) -> np.ndarray:
        """Ball centre at time(s) `t`, shape (3,) or (n, 3) [m]."""
        s = np.asarray(t, dtype=float)[..., None] - self.t0
        return self.pos + self._u * s + self._half_g * s * s  # type: ignore[attr-defined]

    def velocity(self, t) -> np.ndarray:
        """Ball velocity at time(s) `t`, shape (3,) or (n, 3) [m/s]."""
        s = np.asarray(t, dtype=float)[..., None] - self.t0
        return self.vel + self.g * s


@dataclass(frozen=True, kw_only=True)
class Contact:
    """A predicted contact of the ball with the set or the ground."""

    time: float
    """Time of the first state in contact, on the physics grid (continuous for the net model) [s]."""
    kind: ContactKind
    """``NET``, ``RIM`` (the rim or a leg: the set's frame) or ``GROUND``."""
    pos: tuple[float, float, float]
    """Ball centre then [m]."""


@dataclass(frozen=True, kw_only=True)
class FlightPath:
    """The predicted path: ballistic arcs in time order, the contacts between them, why it ends."""

    arcs: tuple[Arc, ...] = ()
    """Ballistic pieces, contiguous in time."""
    contacts: tuple[Contact, ...] = ()
    """Predicted contacts in time order."""
    end: str = "horizon"
    """Why the path ends: ``horizon``, ``ground``, ``rim`` (without replay), ``settled``, ``invalid``."""
    reason: str = ""
    """Detail for an ``invalid`` path (the bad input)."""

    @property
    def ok(self) -> bool:
        """Whether the path could be predicted at all."""
        return self.end != "invalid" and bool(self.arcs)

    @property
    def t_end(self) -> float:
        """Last time covered [s]."""
        return self.arcs[-1].t1 if self.arcs else math.nan

    def arc_at(self, t: float) -> Arc:
        """The arc covering time `t` (the first or last one outside the path; during a replayed
        contact, the arc after it)."""
        for arc in self.arcs:
            if t <= arc.t1:
                return arc
        return self.arcs[-1]

    def position(self, t: float) -> np.ndarray:
        """Predicted ball centre at time `t` [m]."""
        return self.arc_at(t).position(t)

    def velocity(self, t: float) -> np.ndarray:
        """Predicted ball velocity at time `t` [m/s]."""
        return self.arc_at(t).velocity(t)

    def sample(self, dt: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
        """Times, shape (n,) [s], and positions, shape (n, 3) [m], every `dt` along the path."""
        if not self.arcs:
            return np.zeros(0), np.zeros((0, 3))
        times = np.arange(self.arcs[0].t0, self.t_end + 1e-12, dt)
        return times, np.array([self.position(t) for t in times])
