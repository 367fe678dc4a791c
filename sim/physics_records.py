"""What `sim.physics.Physics` hands out: step results, snapshots and observations (immutable)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.contacts import ContactEvent


@dataclass(frozen=True, kw_only=True)
class StepResult:
    """What happened during one call of `Physics.step`."""

    events: tuple[ContactEvent, ...]
    """Ball contact events of every substep, in time order."""
    substeps: int
    """Substeps actually taken (fewer than asked when the physics diverged)."""
    diverged: str | None = None
    """Why the physics is invalid (NaN, blow-up), or ``None`` when all is well."""


def compute_diverged(events: list[ContactEvent], k: int, why: str) -> StepResult:
    """The result of a call that stopped at its substep `k` because the state went bad."""
    return StepResult(events=tuple(events), substeps=k + 1, diverged=why)


@dataclass(frozen=True, kw_only=True)
class PhysicsSnapshot:
    """A full copy of the simulation state; `Physics.restore` makes it current again."""

    state: np.ndarray
    """MuJoCo integration state (``mjSTATE_INTEGRATION``: time, qpos, qvel, act, warm start, ctrl, ...)."""
    gravity_on: bool
    """Whether gravity was on."""
    active_contacts: frozenset[tuple[int, int]]
    """The ball's contacts at the snapshot, so events continue seamlessly after a restore."""

    @property
    def time(self) -> float:
        """Simulation time of the snapshot [s]."""
        return float(self.state[0])

    @property
    def nbytes(self) -> int:
        """Memory held by the snapshot [bytes]."""
        return int(self.state.nbytes)


@dataclass(frozen=True, kw_only=True)
class Observation:
    """What the robots' decisions may know of the world at one instant (copied arrays)."""

    time: float
    """Simulation time [s]."""
    ball_pos: np.ndarray
    """Ball centre, world frame, shape (3,) [m]."""
    ball_vel: np.ndarray
    """Ball linear velocity, shape (3,) [m/s]."""
    ball_angvel: np.ndarray
    """Ball angular velocity, shape (3,) [rad/s]."""
    arm_q: np.ndarray
    """Joint positions of the four arms, shape (4, 7) [rad]."""
    arm_dq: np.ndarray
    """Joint speeds of the four arms, shape (4, 7) [rad/s]."""
