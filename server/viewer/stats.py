"""What the viewer measures of its stream, shown in the page: scene updates per second, the delay
from a pose being published by the match to its frame being flushed to the browsers, browsers."""

from __future__ import annotations

import collections
import time

import numpy as np
import viser


class StreamStats:
    """Rolling figures over the last `window` [s] of wall time."""

    def __init__(self, *, window: float = 5.0) -> None:
        self.window = window
        self._samples: collections.deque[tuple[float, float]] = collections.deque()
        self._shown_at = 0.0

    def add(self, sent: float, flushed: float) -> None:
        """A frame published at Unix time `sent` [s] and flushed at `flushed` [s]."""
        self._samples.append((flushed, flushed - sent))
        while self._samples and self._samples[0][0] < flushed - self.window:
            self._samples.popleft()

    def compute(self) -> tuple[float, float, float]:
        """Updates per second, median and 95th-percentile delay [ms] (NaN when nothing came)."""
        while self._samples and self._samples[0][0] < time.time() - self.window:
            self._samples.popleft()
        if len(self._samples) < 2:
            return 0.0, float("nan"), float("nan")
        times = np.asarray([t for t, _ in self._samples])
        delays = 1e3 * np.asarray([d for _, d in self._samples])
        rate = (len(times) - 1) / max(times[-1] - times[0], 1e-9)
        return rate, float(np.median(delays)), float(np.percentile(delays, 95))

    def show(self, handle: viser.GuiMarkdownHandle, browsers: int, *, every: float = 1.0) -> None:
        """Write the figures into `handle` at most once per `every` [s]."""
        now = time.monotonic()
        if now - self._shown_at < every:
            return
        self._shown_at = now
        handle.content = f"<small>viewer: {self.describe(browsers)}</small>"

    def describe(self, browsers: int) -> str:
        """The figures in one line."""
        rate, median, p95 = self.compute()
        return (
            f"{rate:.0f} scene updates/s · publish → sent {median:.1f} ms median "
            f"({p95:.1f} ms p95) · {browsers} browser{'s' if browsers != 1 else ''}"
        )
