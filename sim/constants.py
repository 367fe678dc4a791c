"""Teams, seats and names shared by every package."""

from __future__ import annotations

import enum

NUM_ROBOTS = 4
"""Robots in a match, numbered 0-3 counter-clockwise starting at (+1, +1)."""


class Team(enum.Enum):
    """The two teams. Partners stand side by side; each opponent is across the net."""

    RED = "red"
    BLUE = "blue"


ROBOT_TEAM: tuple[Team, ...] = (Team.RED, Team.BLUE, Team.BLUE, Team.RED)
"""Team of each robot: red = robots 0 and 3, blue = robots 1 and 2."""

ARM_JOINTS: tuple[str, ...] = tuple(f"panda_joint{i}" for i in range(1, 8))
"""The seven actuated Panda joints, in kinematic order (URDF names, unprefixed)."""


def robot_prefix(robot: int) -> str:
    """Name prefix of everything belonging to `robot` in the arena (e.g. ``robot2/``)."""
    check_robot(robot)
    return f"robot{robot}/"


def check_robot(robot: int) -> int:
    """Return `robot` if it is a valid robot index, else raise ``ValueError``."""
    if isinstance(robot, bool) or not isinstance(robot, int) or not 0 <= robot < NUM_ROBOTS:
        raise ValueError(f"`robot` must be an integer in 0-{NUM_ROBOTS - 1}, got {robot!r}")
    return robot


def partner(robot: int) -> int:
    """The robot beside `robot`, on its team: 0 <-> 3, 1 <-> 2."""
    return NUM_ROBOTS - 1 - check_robot(robot)


def opponents(robot: int) -> tuple[int, ...]:
    """The robots of the other team, in index order."""
    return team_robots(other_team(ROBOT_TEAM[check_robot(robot)]))


def other_team(team: Team) -> Team:
    """The opposing team."""
    return Team.BLUE if team is Team.RED else Team.RED


def team_robots(team: Team) -> tuple[int, ...]:
    """Robot indices of `team`, in index order."""
    return tuple(i for i, t in enumerate(ROBOT_TEAM) if t is team)
