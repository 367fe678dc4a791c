"""Camera presets of the viewer, chosen per browser: free, overhead, courtside, follow the ball."""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np
import viser

PRESETS = ("Free", "Overhead", "Courtside", "Follow ball")
"""The options of the camera control, in the order shown."""


@dataclass(frozen=True, kw_only=True)
class CameraPose:
    """Where a camera is and what it looks at."""

    position: tuple[float, float, float]
    """Camera position [m]."""
    look_at: tuple[float, float, float]
    """Point looked at [m]."""


OVERHEAD = CameraPose(position=(0.0, -0.01, 6.5), look_at=(0.0, 0.0, 0.0))
"""Straight down on the court (a hair off vertical so that +y stays up in the picture)."""
COURTSIDE = CameraPose(position=(3.4, 0.0, 1.3), look_at=(0.0, 0.0, 0.4))
"""At the court's edge, looking across the net between the two teams."""
INITIAL = CameraPose(position=(2.6, -2.6, 2.0), look_at=(0.0, 0.0, 0.3))
"""The view a browser opens with."""
FOLLOW_OFFSET = np.array([1.6, -1.6, 1.1])
"""Offset of the following camera from the ball [m]."""
FOLLOW_SMOOTHING = 0.15
"""Share of the way to the ball's point the following camera moves per frame."""


def compute_follow_pose(look_at: np.ndarray, ball: np.ndarray) -> CameraPose:
    """The following camera's next pose: its look-at point eased toward `ball` [m] (kept above
    the ground), the camera at a fixed offset from it."""
    target = np.asarray(ball, dtype=float).copy()
    target[2] = max(target[2], 0.2)
    point = look_at + FOLLOW_SMOOTHING * (target - look_at)
    return CameraPose(position=tuple(point + FOLLOW_OFFSET), look_at=tuple(point))


class Cameras:
    """Which preset each browser chose; moves the cameras of those that follow the ball."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._following: dict[int, np.ndarray] = {}

    def choose(self, client: viser.ClientHandle, preset: str) -> None:
        """Apply `preset` (one of `PRESETS`) to `client`'s camera."""
        if preset not in PRESETS:
            raise ValueError(f"camera preset must be one of {PRESETS}, got {preset!r}")
        with self._lock:
            self._following.pop(client.client_id, None)
            if preset == "Follow ball":
                self._following[client.client_id] = np.asarray(client.camera.look_at, dtype=float)
        pose = {"Overhead": OVERHEAD, "Courtside": COURTSIDE}.get(preset)
        if pose is not None:
            with client.atomic():
                client.camera.position = pose.position
                client.camera.look_at = pose.look_at

    def forget(self, client_id: int) -> None:
        with self._lock:
            self._following.pop(client_id, None)

    def update(self, server: viser.ViserServer, ball: np.ndarray) -> None:
        """Move every following camera one frame toward the ball at `ball` [m]."""
        with self._lock:
            following = dict(self._following)
        clients = server.get_clients()
        for client_id, look_at in following.items():
            client = clients.get(client_id)
            if client is None:
                self.forget(client_id)
                continue
            pose = compute_follow_pose(look_at, ball)
            with client.atomic():
                client.camera.position = pose.position
                client.camera.look_at = pose.look_at
            with self._lock:
                if client_id in self._following:
                    self._following[client_id] = np.asarray(pose.look_at)
