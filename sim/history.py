"""A bounded, time-indexed store of match keyframes for seeking (rewind) and replay."""

from __future__ import annotations

import bisect
import math
from collections import deque
from dataclasses import dataclass
from typing import Any

from sim.config import check_positive


@dataclass(frozen=True, kw_only=True)
class Keyframe:
    """Everything needed to continue the match exactly from one tick."""

    tick: int
    """Tick counter at the keyframe."""
    time: float
    """Simulation time at the keyframe [s]."""
    payload: Any
    """The match's own snapshot (immutable)."""
    nbytes: int
    """Memory the payload holds [bytes]."""


class History:
    """Keyframes every `interval` of sim time, the last `horizon` of sim time kept.

    Seeking to a time restores the latest keyframe at or before it; the match then steps forward
    deterministically to the exact tick, so the keyframe interval trades memory for seek latency.
    """

    def __init__(self, *, horizon: float = 900.0, interval: float = 0.1) -> None:
        check_positive("horizon", horizon)
        check_positive("interval", interval)
        self.horizon = horizon
        self.interval = interval
        self._frames: deque[Keyframe] = deque()
        self._times: deque[float] = deque()
        self._nbytes = 0

    def __len__(self) -> int:
        return len(self._frames)

    @property
    def nbytes(self) -> int:
        """Memory held by all keyframes [bytes]."""
        return self._nbytes

    @property
    def span(self) -> tuple[float, float]:
        """Earliest and latest keyframe times [s]; (0, 0) when empty."""
        if not self._frames:
            return (0.0, 0.0)
        return (self._times[0], self._times[-1])

    def due(self, time: float) -> bool:
        """Whether a keyframe should be recorded at `time` [s]."""
        return time >= self.next_due

    @property
    def next_due(self) -> float:
        """The time from which the next keyframe is due [s] (-inf when there is none yet)."""
        return self._times[-1] + self.interval - 1e-9 if self._frames else -math.inf

    def update(self, frame: Keyframe) -> None:
        """Append `frame` (later than every stored one) and drop frames older than the horizon."""
        if self._frames and frame.tick <= self._frames[-1].tick:
            raise ValueError(
                f"keyframe tick {frame.tick} is not after the last one ({self._frames[-1].tick})"
            )
        self._frames.append(frame)
        self._times.append(frame.time)
        self._nbytes += frame.nbytes
        while self._times[0] < frame.time - self.horizon:
            self._nbytes -= self._frames.popleft().nbytes
            self._times.popleft()

    def find(self, time: float) -> Keyframe:
        """The latest keyframe at or before `time` [s].

        Raises:
            ValueError: if `time` is before the earliest kept keyframe or after the latest.
        """
        lo, hi = self.span
        if not self._frames or not lo <= time <= hi + self.interval:
            raise ValueError(
                f"`time` {time:.3f} s is outside the recorded history [{lo:.3f}, {hi:.3f}] s"
            )
        index = bisect.bisect_right(self._times, time + 1e-9) - 1
        return self._frames[index]

    def truncate_after(self, tick: int) -> None:
        """Forget keyframes later than `tick` (the timeline branches there)."""
        while self._frames and self._frames[-1].tick > tick:
            self._nbytes -= self._frames.pop().nbytes
            self._times.pop()
