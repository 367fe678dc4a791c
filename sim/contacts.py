"""Classify the ball's contacts per substep into events: net, rim, paddle, robot body, ground."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from sim.arena import BALL, GROUND, NET_SURFACE, paddle_geom_name
from sim.constants import NUM_ROBOTS, robot_prefix
from sim.events import ContactKind


@dataclass(frozen=True, kw_only=True)
class ContactEvent:
    """The ball starting or ending contact with something, at one substep."""

    time: float
    """Simulation time of the state in which the contact was found (before the substep's
    integration: the time of `pos`) [s]."""
    kind: ContactKind
    """What the ball touched."""
    robot: int | None
    """The robot touched (for `PADDLE` and `ROBOT`), else ``None``."""
    begin: bool
    """``True`` when the contact starts at this substep, ``False`` when it ends."""
    pos: tuple[float, float, float]
    """Ball centre at the substep, world frame [m]."""


_NO_ROBOT = -1


def build_geom_table(model: mujoco.MjModel) -> tuple[np.ndarray, np.ndarray]:
    """Per-geom (kind, robot) tables for `model`; kind 0 marks the ball itself.

    Looks everything up by name, so geom order does not matter.
    """
    kinds = np.zeros(model.ngeom, dtype=np.int8)
    robots = np.full(model.ngeom, _NO_ROBOT, dtype=np.int8)
    for geom_id in range(model.ngeom):
        name = model.geom(geom_id).name
        body_name = model.body(model.geom_bodyid[geom_id]).name
        if name == BALL:
            continue
        if name == GROUND:
            kinds[geom_id] = ContactKind.GROUND
        elif name == NET_SURFACE:
            kinds[geom_id] = ContactKind.NET
        elif name.startswith("net/"):
            kinds[geom_id] = ContactKind.RIM
        else:
            for robot in range(NUM_ROBOTS):
                if body_name.startswith(robot_prefix(robot)):
                    robots[geom_id] = robot
                    is_paddle = name == paddle_geom_name(robot)
                    kinds[geom_id] = ContactKind.PADDLE if is_paddle else ContactKind.ROBOT
                    break
            else:
                raise ValueError(f"geom {name!r} on body {body_name!r} belongs to no known part")
    return kinds, robots


class ContactTracker:
    """Turns the contact list of each substep into begin/end events of the ball's contacts."""

    def __init__(self, model: mujoco.MjModel) -> None:
        kinds, robots = build_geom_table(model)
        # Per geom: the (kind, robot) key of a contact with the ball, as Python ints.
        self._keys = list(zip(kinds.tolist(), robots.tolist()))
        self._ball_geom = model.geom(BALL).id
        self._ball_body = model.body(BALL).id
        self.active: frozenset[tuple[int, int]] = frozenset()
        """The (kind, robot) pairs in contact with the ball at the last substep."""

    def update(self, data: mujoco.MjData, out: list[ContactEvent], time: float) -> None:
        """Append to `out` the events of the substep just stepped in `data`.

        MuJoCo finds contacts (and body poses) in ``mj_step1`` for the state before integration:
        `time` [s] is that state's time, which the events carry with the ball centre then.
        """
        if data.ncon == 0 and not self.active:
            return
        now = set()
        if data.ncon:
            ball, keys = self._ball_geom, self._keys
            for g1, g2 in data.contact.geom.tolist():
                if g1 == ball:
                    now.add(keys[g2])
                elif g2 == ball:
                    now.add(keys[g1])
        if now == self.active:
            return
        pos = tuple(float(x) for x in data.xpos[self._ball_body])
        time = float(time)
        for key in sorted(now - self.active):
            out.append(_event(time, key, True, pos))
        for key in sorted(self.active - now):
            out.append(_event(time, key, False, pos))
        self.active = frozenset(now)


def _event(time: float, key: tuple[int, int], begin: bool, pos: tuple) -> ContactEvent:
    kind, robot = key
    return ContactEvent(
        time=time,
        kind=ContactKind(kind),
        robot=None if robot == _NO_ROBOT else robot,
        begin=begin,
        pos=pos,
    )
