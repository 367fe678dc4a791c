"""Export of the last minutes as a ``.viser`` recording that plays offline in viser's player.

The viewer keeps the poses of the last `seconds` of the stream, sampled at `rate`. An export draws
the arena once more in a private viser server that no browser ever joins (bound to loopback on a
free port) and records those poses into it, so that the live page is never disturbed.
"""

from __future__ import annotations

import collections
import threading
from collections.abc import Callable

import numpy as np
import viser

from server.viewer.scene import ArenaScene
from server.wire.session import free_port


class Recorder:
    """A rolling buffer of poses and its export to ``.viser`` bytes."""

    def __init__(self, *, seconds: float = 120.0, rate: float = 30.0) -> None:
        if not 1.0 <= seconds <= 900.0:
            raise ValueError(f"`export_seconds` must be in [1, 900], got {seconds!r}")
        self.seconds, self.period = seconds, 1.0 / rate
        self._lock = threading.Lock()
        self._frames: collections.deque[tuple[float, np.ndarray]] = collections.deque()

    def add(self, time: float, poses: np.ndarray) -> None:
        """Keep the poses (n, 7) of sim `time` [s] if a sample period has passed since the last."""
        with self._lock:
            if self._frames and time < self._frames[-1][0]:
                self._frames.clear()  # A seek or a reset went back in time: a new story starts.
            if self._frames and time - self._frames[-1][0] < self.period:
                return
            self._frames.append((time, np.array(poses, dtype=np.float32)))
            while self._frames and self._frames[0][0] < time - self.seconds:
                self._frames.popleft()

    @property
    def span(self) -> tuple[float, float] | None:
        """First and last sim time [s] held, if any."""
        with self._lock:
            return (self._frames[0][0], self._frames[-1][0]) if self._frames else None

    def export(self, scene: dict, fetch_mesh: Callable[[str], bytes]) -> bytes:
        """The held frames as a ``.viser`` recording of the arena described by `scene`."""
        with self._lock:
            frames = list(self._frames)
        if not frames:
            raise RuntimeError("nothing to export yet: no poses have arrived")
        server = viser.ViserServer(host="127.0.0.1", port=free_port("127.0.0.1"), verbose=False)
        try:
            arena = ArenaScene(server, scene, fetch_mesh)
            server.scene.set_up_direction("+z")
            arena.update(frames[0][1])
            recording = server.get_scene_serializer()
            last = frames[0][0]
            for time, poses in frames:
                recording.insert_sleep(time - last)
                arena.update(poses)
                last = time
            return recording.serialize()
        finally:
            server.stop()
