"""Frozen configuration of the arena and its physics (every number of the world lives here)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sim.constants import NUM_ROBOTS


def check_range(name: str, value: float, low: float, high: float) -> None:
    """Raise ``ValueError`` naming `name` unless ``low <= value <= high`` (and finite)."""
    if not (isinstance(value, (int, float)) and math.isfinite(value) and low <= value <= high):
        raise ValueError(f"`{name}` must be in [{low}, {high}], got {value!r}")


def check_count(name: str, value: int, low: int, high: int) -> None:
    """Raise ``ValueError`` naming `name` unless `value` is an integer in ``[low, high]``."""
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise ValueError(f"`{name}` must be an integer in [{low}, {high}], got {value!r}")


def check_positive(name: str, value: float) -> None:
    """Raise ``ValueError`` naming `name` unless `value` is finite and > 0."""
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ValueError(f"`{name}` must be a finite number > 0, got {value!r}")


def check_vector(name: str, value, size: int) -> np.ndarray:
    """`value` as a float array of shape (`size`,); ``ValueError`` naming `name` unless it has
    that shape and only finite numbers."""
    arr = np.asarray(value, dtype=float)
    if arr.shape != (size,):
        raise ValueError(f"`{name}` must have shape ({size},), got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"`{name}` must be finite, got {arr}")
    return arr


@dataclass(frozen=True, kw_only=True)
class NetConfig:
    """The Spikeball set: a round trampoline net on a rim of capsules, standing on legs."""

    radius: float = 0.457
    """Inner radius of the set, to the rim's centre line [m] (official 0.914 m diameter)."""
    height: float = 0.203
    """Height of the net surface above the ground [m] (official 8 in)."""
    thickness: float = 0.01
    """Thickness of the net surface slab (its top is at `height`) [m]."""
    rim_radius: float = 0.015
    """Radius of the rim capsules [m]."""
    rim_segments: int = 24
    """Number of capsules approximating the rim ring."""
    legs: int = 5
    """Number of legs."""
    leg_radius: float = 0.012
    """Radius of a leg capsule [m]."""
    leg_splay: float = 1.1
    """A leg's foot is this many times farther from the net's axis than its top [1]."""
    restitution: float = 0.62
    """Coefficient of restitution of the net surface (a ball dropped from 1.52 m above the ground
    rebounds ~0.51 m above the net)."""
    stiffness: float = 5.0e4
    """Contact stiffness of the net surface, direct-mode solref [1/s^2]; lower is a softer trampoline."""

    def __post_init__(self) -> None:
        for name in ("radius", "height", "thickness", "rim_radius", "leg_radius", "stiffness"):
            check_positive(f"net.{name}", getattr(self, name))
        check_range("net.restitution", self.restitution, 0.0, 1.0)
        check_range("net.rim_segments", self.rim_segments, 8, 256)
        check_range("net.legs", self.legs, 3, 16)
        check_range("net.leg_splay", self.leg_splay, 1.0, 3.0)


@dataclass(frozen=True, kw_only=True)
class BallConfig:
    """The ball: a light sphere on a free joint."""

    radius: float = 0.0485
    """Ball radius [m] (official 12 in circumference)."""
    mass: float = 0.03
    """Ball mass [kg]."""

    def __post_init__(self) -> None:
        check_positive("ball.radius", self.radius)
        check_positive("ball.mass", self.mass)


@dataclass(frozen=True, kw_only=True)
class PaddleConfig:
    """A flat disk on each arm's flange; its outward normal is the striking direction."""

    radius: float = 0.11
    """Paddle disk radius [m]."""
    thickness: float = 0.012
    """Paddle disk thickness [m]."""
    handle: float = 0.03
    """Gap between the flange and the disk's edge along the flange axis [m]. The disk's plane
    contains the flange axis, like a racket held by its handle."""
    mass: float = 0.25
    """Paddle mass [kg]."""
    restitution: float = 0.8
    """Coefficient of restitution of ball on paddle."""
    stiffness: float = 2.0e5
    """Contact stiffness of the paddle face, direct-mode solref [1/s^2]."""

    def __post_init__(self) -> None:
        for name in ("radius", "thickness", "handle", "mass", "stiffness"):
            check_positive(f"paddle.{name}", getattr(self, name))
        check_range("paddle.restitution", self.restitution, 0.0, 1.0)


_READY_Q = (0.0, -0.4, 0.0, -1.9, 0.0, 1.8, 0.785)


@dataclass(frozen=True, kw_only=True)
class ArenaConfig:
    """The whole world: four Pandas around the net, the ball and the ground."""

    bases: tuple[tuple[float, float], ...] = ((1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0))
    """Base position (x, y) on the ground of robots 0-3, counter-clockwise [m]."""
    ready_q: tuple[float, ...] = _READY_Q
    """Ready pose of every arm, joints 1-7 [rad]."""
    armature: float = 0.1
    """Rotor inertia added to every arm joint [kg m^2]."""
    torque_limits: tuple[float, ...] = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)
    """Panda torque limits, joints 1-7 [N m]."""
    servo_stiffness: tuple[float, ...] = (700.0, 1700.0, 1100.0, 900.0, 85.0, 95.0, 60.0)
    """Joint servo stiffness between two computations of the arm control law, joints 1-7
    [N m/rad] (about the diagonal of the operational-space law's at the ready pose)."""
    servo_damping: tuple[float, ...] = (45.0, 120.0, 75.0, 60.0, 7.0, 8.0, 5.0)
    """Joint servo damping, joints 1-7 [N m s/rad]."""
    net: NetConfig = field(default_factory=NetConfig)
    """The Spikeball set."""
    ball: BallConfig = field(default_factory=BallConfig)
    """The ball."""
    paddle: PaddleConfig = field(default_factory=PaddleConfig)
    """The paddle on every flange."""
    ground_solref: tuple[float, float] = (0.02, 1.0)
    """Ground contact (timeconst [s], dampratio): soft and critically damped, the ball does not bounce."""
    friction: float = 0.6
    """Sliding friction of every contact with the ball."""
    torsional_friction: float = 0.005
    """Torsional friction of every contact with the ball [m]."""
    rolling_friction: float = 0.0001
    """Rolling friction of every contact with the ball [m]."""
    max_ball_speed: float = 60.0
    """A ball faster than this is taken as a physics blow-up [m/s]."""
    timestep: float = 0.001
    """Physics timestep [s] (1 ms or less for fast balls)."""
    gravity: float = 9.81
    """Magnitude of gravity when switched on [m/s^2]."""

    def __post_init__(self) -> None:
        if len(self.bases) != NUM_ROBOTS or any(len(b) != 2 for b in self.bases):
            raise ValueError(f"`bases` must be {NUM_ROBOTS} (x, y) pairs, got {self.bases!r}")
        for i, (x, y) in enumerate(self.bases):
            check_range(f"bases[{i}].x", x, -10.0, 10.0)
            check_range(f"bases[{i}].y", y, -10.0, 10.0)
            if math.hypot(x, y) < self.net.radius + 0.2:
                raise ValueError(
                    f"`bases[{i}]` = {(x, y)} is inside the net (radius {self.net.radius} m)"
                )
        if len(self.ready_q) != 7:
            raise ValueError(f"`ready_q` must have 7 joint angles, got {len(self.ready_q)}")
        if len(self.torque_limits) != 7:
            raise ValueError(f"`torque_limits` must have 7 values, got {len(self.torque_limits)}")
        for i, t in enumerate(self.torque_limits):
            check_positive(f"torque_limits[{i}]", t)
        for name in ("servo_stiffness", "servo_damping"):
            gains = getattr(self, name)
            if len(gains) != 7:
                raise ValueError(f"`{name}` must have 7 values, got {len(gains)}")
            for i, gain in enumerate(gains):
                check_range(f"{name}[{i}]", gain, 0.0, 1e5)
        check_range("armature", self.armature, 0.0, 10.0)
        check_range("friction", self.friction, 0.0, 5.0)
        check_range("torsional_friction", self.torsional_friction, 0.0, 1.0)
        check_range("rolling_friction", self.rolling_friction, 0.0, 1.0)
        check_positive("max_ball_speed", self.max_ball_speed)
        check_range("timestep", self.timestep, 1e-5, 0.002)
        check_range("gravity", self.gravity, 0.0, 100.0)
        check_positive("ground_solref[0]", self.ground_solref[0])
        check_positive("ground_solref[1]", self.ground_solref[1])

    @property
    def contact_friction(self) -> list[float]:
        """MuJoCo friction triple of the ball's contacts: sliding, torsional, rolling."""
        return [self.friction, self.torsional_friction, self.rolling_friction]

    def base_yaw(self, robot: int) -> float:
        """Yaw of `robot`'s base so that its x axis points at the net centre [rad]."""
        x, y = self.bases[robot]
        return math.atan2(-y, -x)
