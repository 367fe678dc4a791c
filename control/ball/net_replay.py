"""A robot-free copy of the arena that integrates the ball through its contacts with the set.

Between contacts the ball's flight is closed form (`control.ball.flight`); a spring contact on a 1 ms
grid, however, has an outcome that depends on where between two steps it begins, so no fixed
restitution reproduces MuJoCo to the millimetre. `ContactReplay` steps the few milliseconds of a
contact in a copy of the arena without the arms: same geoms, solver and options, so the result is
MuJoCo's own (bit for bit, since the arms never touch the set and the ball's constraint rows are
decoupled from theirs).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from sim import ContactKind
from sim.arena import BALL, GROUND, NET_SURFACE, build_arena_spec
from sim.config import ArenaConfig


@dataclass(frozen=True, kw_only=True, eq=False)
class ReplayContact:
    """A contact begun during a replay."""

    step: int
    """Steps from the replay's start to the first state in contact (MuJoCo finds the contacts of
    a step's starting state)."""
    kind: ContactKind
    """What the ball touched: ``NET``, ``RIM`` (the rim or a leg: the set's frame) or ``GROUND``."""
    pos: np.ndarray
    """Ball centre in that state, shape (3,) [m]."""


@dataclass(frozen=True, kw_only=True, eq=False)
class ReplayResult:
    """The ball state after a replayed stretch of flight."""

    steps: int
    """Timesteps taken."""
    pos: np.ndarray
    """Ball centre at the end, shape (3,) [m]."""
    vel: np.ndarray
    """Ball velocity at the end, shape (3,) [m/s]."""
    angvel: np.ndarray
    """Ball spin at the end, shape (3,) [rad/s]."""
    contacts: tuple[ReplayContact, ...]
    """Contacts begun, in time order."""


def build_ball_world_spec(cfg: ArenaConfig | None = None) -> mujoco.MjSpec:
    """The arena's MjSpec with the four robots (bodies, actuators, keyframe) removed."""
    spec = build_arena_spec(cfg)
    for body in list(spec.worldbody.bodies):
        if body.name.startswith("robot"):
            spec.delete(body)
    for actuator in list(spec.actuators):
        spec.delete(actuator)
    for key in list(spec.keys):
        spec.delete(key)
    return spec


_PART_KIND = {
    "ground": ContactKind.GROUND,
    "leg": ContactKind.RIM,
    "net": ContactKind.NET,
    "rim": ContactKind.RIM,
}
"""What each part of the world counts as. A contact begins when the ball starts touching a part it
was not touching, so a ball going from the rim to a leg begins a second (``RIM``) contact."""


def _geom_part(name: str) -> str:
    if name == NET_SURFACE:
        return "net"
    if name == GROUND:
        return "ground"
    if name.startswith("net/rim"):
        return "rim"
    return "leg"


class ContactReplay:
    """Owns the ball world's MjModel/MjData; `replay` steps the ball from a given state."""

    def __init__(self, cfg: ArenaConfig | None = None, *, gravity_on: bool = True) -> None:
        self.cfg = cfg or ArenaConfig()
        self.model = build_ball_world_spec(self.cfg).compile()
        self.data = mujoco.MjData(self.model)
        self._ball_geom = self.model.geom(BALL).id
        self._parts = [_geom_part(self.model.geom(i).name) for i in range(self.model.ngeom)]
        self.set_gravity(gravity_on)

    def set_gravity(self, on: bool) -> None:
        """Switch gravity on or off, like `sim.Physics.set_gravity`."""
        self.model.opt.gravity[:] = (0.0, 0.0, -self.cfg.gravity if on else 0.0)

    def replay(self, pos, vel, angvel, *, until, max_steps: int) -> ReplayResult:
        """Step the ball from (`pos`, `vel`, `angvel`) while ``until(pos)`` is false.

        Stops at the first step after which the ball has no contact and ``until(pos)`` is true, at
        a ground contact, or after `max_steps`.
        """
        d = self.data
        mujoco.mj_resetData(self.model, d)
        d.qpos[:3] = pos
        d.qpos[3:7] = (1.0, 0.0, 0.0, 0.0)
        d.qvel[:3] = vel
        d.qvel[3:6] = angvel
        contacts: list[ReplayContact] = []
        active: set[str] = set()
        steps = 0
        m, ball, parts, step = self.model, self._ball_geom, self._parts, mujoco.mj_step
        pos, before = d.qpos[:3], np.empty(3)
        while steps < max_steps:
            before[:] = pos  # The state whose contacts the step finds.
            step(m, d)
            steps += 1
            n = d.ncon
            now = {parts[g2 if g1 == ball else g1] for g1, g2 in d.contact.geom[:n].tolist()}
            if now != active:
                for part in sorted(now - active):
                    contacts.append(ReplayContact(step=steps - 1, kind=_PART_KIND[part],
                                                  pos=before.copy()))  # fmt: skip
                active = now
            if "ground" in now or (not now and until(pos)):
                break
        return ReplayResult(
            steps=steps,
            pos=d.qpos[:3].copy(),
            vel=d.qvel[:3].copy(),
            angvel=d.qvel[3:6].copy(),
            contacts=tuple(contacts),
        )
