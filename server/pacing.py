"""Pacing of simulated time against the wall clock: the one place the loop sleeps."""

from __future__ import annotations

import math
import time


class Pacer:
    """Keeps ``sim time / wall time`` at a factor; factor 0 runs as fast as possible.

    A change of factor (or a jump in sim time, e.g. a seek) restarts the reference point, so the
    loop neither races to catch up nor stalls.
    """

    def __init__(self, clock=time.perf_counter, sleep=time.sleep) -> None:
        self._clock = clock
        self._sleep = sleep
        self._factor = 0.0
        self._sim0 = 0.0
        self._wall0 = 0.0
        self._last_sim: float | None = None

    def count_ticks(
        self, sim_time: float, factor: float, *, tick: float, lead: float, at_most: int
    ) -> int:
        """How many ticks of `tick` [s] of sim time to play now, so that the match ends them at
        most `lead` [s] of wall time ahead of the clock at `factor` (at least 1; `at_most` when
        the factor is 0, as fast as possible; 1 until `update` has set the reference)."""
        if factor <= 0:
            return at_most
        if factor != self._factor or self._last_sim is None or sim_time < self._last_sim:
            return 1
        ahead = self._wall0 + (sim_time - self._sim0) / factor - self._clock()
        return max(1, min(at_most, math.floor((lead - ahead) * factor / tick + 1e-9)))

    def update(
        self,
        sim_time: float,
        factor: float,
        *,
        max_lag: float = 0.25,
        min_sleep: float = 0.002,
        wake_in: float = math.inf,
    ) -> None:
        """Sleep until the wall clock catches up with `sim_time` at `factor` (no-op when 0), or
        for `wake_in` [s] if that comes first (the loop has something to do then).

        The loop sleeps only once it is `min_sleep` [s] ahead (a tick of 1 ms is not worth a sleep
        and a wake-up of its own); if it falls more than `max_lag` [s] of wall time behind, the
        reference restarts rather than running fast to catch up.
        """
        now = self._clock()
        jumped = (
            self._last_sim is None or sim_time < self._last_sim or sim_time - self._last_sim > 1.0
        )
        if factor != self._factor or jumped:
            self._factor, self._sim0, self._wall0 = factor, sim_time, now
        self._last_sim = sim_time
        if factor <= 0:
            return
        due = self._wall0 + (sim_time - self._sim0) / factor
        if due - now >= min_sleep:
            nap = min(due - now, wake_in)
            if nap > 0:
                self._sleep(nap)
        elif now - due > max_lag:
            self._sim0, self._wall0 = sim_time, now
