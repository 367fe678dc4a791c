"""What the viewer draws over the arena: a short fading trail behind the ball, and the predicted
ball path up to the planned contact of the latest ``attempt`` event (with that contact point and the
strike's target).

The path is rebuilt from the wire alone: the ball's state when the attempt arrives, gravity from the
game's parameters, and the attempt's planned contact (``intercept`` at ``t_hit``). When the ball
bounces off the net before that contact, the path is the arc down to the net's surface and then
the one arc from that bounce point that meets the planned contact at the planned time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import viser

from server.viewer.scene import TEAM_RGB

GRAVITY = np.array([0.0, 0.0, -9.81])
"""Gravity when the game's ``gravity`` parameter is on [m/s^2]."""


@dataclass(frozen=True, kw_only=True)
class NetDisk:
    """The net's surface as the prediction sees it."""

    centre: tuple[float, float, float] = (0.0, 0.0, 0.203)
    """Centre of the top of the surface [m]."""
    radius: float = 0.442
    """Radius of the surface [m]."""
    ball_radius: float = 0.0485
    """Ball radius [m]."""


def compute_predicted_path(
    pos: np.ndarray,
    vel: np.ndarray,
    gravity: np.ndarray,
    duration: float,
    intercept: np.ndarray,
    net: NetDisk,
    *,
    samples: int = 40,
) -> np.ndarray:
    """Points (m, 3) [m] of the ball's path from `pos`, `vel` until the contact planned
    `duration` [s] later at `intercept`: one arc, or the arc to a net bounce and the arc from it."""
    duration = max(duration, 1e-3)
    s = np.linspace(0.0, duration, samples)[:, None]
    arc = pos + vel * s + 0.5 * gravity * s * s
    if np.linalg.norm(arc[-1] - intercept) < 0.05:
        return arc
    bounce = _net_crossing(pos, vel, gravity, duration, net)
    if bounce is None:
        return arc
    t_b, b = bounce
    tau = max(duration - t_b, 1e-3)
    v2 = (intercept - b - 0.5 * gravity * tau * tau) / tau
    n1 = max(int(samples * t_b / duration), 2)
    s1 = np.linspace(0.0, t_b, n1)[:, None]
    s2 = np.linspace(0.0, tau, max(samples - n1, 2))[:, None]
    first = pos + vel * s1 + 0.5 * gravity * s1 * s1
    second = b + v2 * s2 + 0.5 * gravity * s2 * s2
    return np.concatenate([first, second[1:]])


def _net_crossing(pos, vel, gravity, duration, net: NetDisk) -> tuple[float, np.ndarray] | None:
    """The first time in [0, `duration`] [s] the ball comes down onto the net's surface, and where."""
    z0 = net.centre[2] + net.ball_radius
    a, b, c = 0.5 * gravity[2], vel[2], pos[2] - z0
    if abs(a) < 1e-12:
        roots = [-c / b] if abs(b) > 1e-12 else []
    else:
        disc = b * b - 4 * a * c
        if disc < 0:
            return None
        r = np.sqrt(disc)
        roots = sorted(((-b - r) / (2 * a), (-b + r) / (2 * a)))
    for t in roots:
        if 0.0 < t <= duration and vel[2] + gravity[2] * t < 0:
            p = pos + vel * t + 0.5 * gravity * t * t
            if np.hypot(p[0] - net.centre[0], p[1] - net.centre[1]) <= net.radius + net.ball_radius:
                return float(t), p
    return None


class Overlay:
    """The trail and the prediction as viser scene nodes (hidden when switched off)."""

    def __init__(self, server: viser.ViserServer, net: NetDisk, *, trail_seconds: float = 0.6):
        self.server, self.net = server, net
        self.trail_seconds = trail_seconds
        self.show_trail = True
        self.show_prediction = True
        self._trail: list[tuple[float, np.ndarray]] = []
        self._trail_handle: viser.LineSegmentsHandle | None = None
        self._plan: dict | None = None
        self._plan_handles: list = []

    def update_trail(self, time: float, ball: np.ndarray) -> None:
        """Add the ball's position at sim `time` [s]; draw the last `trail_seconds` of it."""
        if self._trail and time < self._trail[-1][0]:
            self._trail.clear()  # A seek or a reset went back in time.
        self._trail.append((time, np.asarray(ball, dtype=float)))
        while self._trail and self._trail[0][0] < time - self.trail_seconds:
            self._trail.pop(0)
        if not self.show_trail or len(self._trail) < 2:
            if self._trail_handle is not None:
                self._trail_handle.visible = False
            return
        points = np.asarray([p for _, p in self._trail])
        segments = np.stack([points[:-1], points[1:]], axis=1)
        age = np.linspace(0.15, 1.0, len(segments))[:, None, None]
        colors = (40 + age * np.array([215, 215, 215])).repeat(2, axis=1).astype(np.uint8)
        if self._trail_handle is None:
            self._trail_handle = self.server.scene.add_line_segments(
                "/overlay/trail", points=segments.astype(np.float32), colors=colors,
                thickness=0.012,
            )  # fmt: skip
        else:
            self._trail_handle.points = segments.astype(np.float32)
            self._trail_handle.colors = colors
            self._trail_handle.visible = True

    def update_plan(self, attempt: dict, team: str, pos, vel, time: float, gravity: bool) -> None:
        """Draw the path to the planned contact of `attempt` (an ``attempt`` event as JSON) from
        the ball's state `pos`, `vel` at sim `time` [s]."""
        self.clear_plan()
        self._plan = attempt
        if not self.show_prediction:
            return
        g = GRAVITY if gravity else np.zeros(3)
        intercept = np.asarray(attempt["intercept"], dtype=float)
        points = compute_predicted_path(np.asarray(pos, dtype=float), np.asarray(vel, dtype=float),
                                        g, attempt["t_hit"] - time, intercept, self.net)  # fmt: skip
        rgb = TEAM_RGB.get(team, (255, 255, 255))
        scene = self.server.scene
        segments = np.stack([points[:-1], points[1:]], axis=1).astype(np.float32)
        self._plan_handles = [
            scene.add_line_segments(
                "/overlay/plan/path", points=segments, colors=rgb, thickness=0.008
            ),  # fmt: skip
            scene.add_icosphere(
                "/overlay/plan/contact",
                radius=0.06,
                color=rgb,
                opacity=0.5,
                position=tuple(intercept),
            ),  # fmt: skip
            scene.add_icosphere(
                "/overlay/plan/target",
                radius=0.03,
                color=(255, 255, 255),
                position=tuple(attempt["target"]),
            ),  # fmt: skip
        ]

    def end_plan_after(self, time: float) -> None:
        """Clear the prediction once sim `time` [s] is past its contact (or went back before it)."""
        if self._plan is not None and not (
            self._plan["time"] - 0.05 <= time <= self._plan["t_hit"] + 0.25
        ):
            self.clear_plan()

    def clear_plan(self) -> None:
        for handle in self._plan_handles:
            handle.remove()
        self._plan_handles, self._plan = [], None
