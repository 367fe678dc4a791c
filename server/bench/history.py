"""``spikeball bench history``: memory of the rewind history and the cost of seeking."""

from __future__ import annotations

import json
import statistics
import time
from dataclasses import dataclass

from sim.config import check_count, check_range


def _rss_bytes() -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    return 0


@dataclass(frozen=True, kw_only=True)
class BenchHistory:
    """Play `minutes` of sim time, then report history memory and seek latency."""

    minutes: float = 10.0
    """Simulated minutes to play (games restart when one ends)."""
    seeks: int = 10
    """Random seeks measured at the end."""
    seed: int = 0
    """Match seed."""

    def check(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        check_range("minutes", self.minutes, 0.6, 600.0)
        check_count("seeks", self.seeks, 1, 10_000)
        check_count("seed", self.seed, 0, 2**63 - 1)


def run_bench_history(cmd: BenchHistory) -> int:
    """Measure bytes per sim-minute (keyframes and process RSS) and seek times."""
    import numpy as np

    from server.match import Match, MatchConfig

    match = Match(MatchConfig(seed=cmd.seed, games=10_000))
    warmup = 30.0
    while match.time < warmup:
        match.tick()
    rss0, hist0 = _rss_bytes(), match.history.nbytes
    start = time.perf_counter()
    end = warmup + 60.0 * cmd.minutes
    while match.time < end:
        match.tick()
    wall = time.perf_counter() - start
    minutes = cmd.minutes
    rss1, hist1 = _rss_bytes(), match.history.nbytes
    per_min_hist = (hist1 - hist0) / minutes
    per_min_rss = (rss1 - rss0) / minutes
    frames, n_events = len(match.history), len(match.events)
    rng = np.random.default_rng(cmd.seed)
    lo, hi = match.history.span
    times = []
    # Latest first: a seek forgets the timeline after it, so each target is earlier than the last.
    for target in sorted(rng.uniform(max(lo, hi - 600.0), hi, cmd.seeks), reverse=True):
        target = float(target)
        t0 = time.perf_counter()
        match.seek(target)
        times.append(time.perf_counter() - t0)
    print(f"played {minutes:g} sim-min in {wall:.0f} s wall; {frames} keyframes, "
          f"{n_events} events")  # fmt: skip
    print(f"history: {per_min_hist / 1e6:.2f} MB per sim-minute (keyframes' own count), "
          f"process RSS grew {per_min_rss / 1e6:.2f} MB per sim-minute; "
          f"10 minutes: {10 * max(per_min_hist, per_min_rss) / 1e6:.1f} MB")  # fmt: skip
    print(f"seek within the last 10 min: median {statistics.median(times) * 1e3:.0f} ms, "
          f"max {max(times) * 1e3:.0f} ms over {len(times)} seeks")  # fmt: skip
    print(json.dumps({
        "bench": "history", "sim_minutes": minutes, "keyframes": frames,
        "history_bytes_per_sim_minute": round(per_min_hist), "rss_bytes_per_sim_minute": round(per_min_rss),
        "ten_minutes_mb": round(10 * max(per_min_hist, per_min_rss) / 1e6, 2),
        "seek_ms_median": round(statistics.median(times) * 1e3, 1), "seek_ms_max": round(max(times) * 1e3, 1),
    }))  # fmt: skip
    return 0
