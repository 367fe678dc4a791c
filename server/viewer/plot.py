"""A small live plot in the viewer's panel: the ball's height over the last seconds of sim time."""

from __future__ import annotations

import collections

import numpy as np
import viser
import viser.uplot


class HeightPlot:
    """Ball height [m] against sim time [s], the last `seconds` of it, redrawn at `rate` [Hz]."""

    def __init__(self, gui: viser.GuiApi, *, seconds: float = 10.0, rate: float = 10.0):
        self.seconds, self.period = seconds, 1.0 / rate
        self._samples: collections.deque[tuple[float, float]] = collections.deque()
        self._drawn_at = -np.inf
        self.handle = gui.add_uplot(
            data=(np.zeros(2), np.zeros(2)),
            series=(
                viser.uplot.Series(label="sim time [s]"),
                viser.uplot.Series(label="ball height [m]", stroke="#f1c40f", width=2),
            ),
            scales={
                "x": viser.uplot.Scale(time=False, auto=True),
                "y": viser.uplot.Scale(auto=False, range=(0.0, 2.5)),
            },  # fmt: skip
            legend=viser.uplot.Legend(show=False),
            aspect=2.2,
        )

    def update(self, time: float, height: float, wall: float) -> None:
        """Add a sample at sim `time` [s]; redraw when `period` of `wall` clock [s] has passed."""
        if self._samples and time < self._samples[-1][0]:
            self._samples.clear()  # A seek or a reset went back in time.
        if self._samples and time == self._samples[-1][0]:
            return
        self._samples.append((time, height))
        while self._samples and self._samples[0][0] < time - self.seconds:
            self._samples.popleft()
        if wall - self._drawn_at < self.period or len(self._samples) < 2:
            return
        self._drawn_at = wall
        data = np.asarray(self._samples)
        self.handle.data = (data[:, 0], data[:, 1])
