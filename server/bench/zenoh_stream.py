"""``spikeball bench zenoh``: what the Zenoh service costs the match and what a subscriber gets.

The match is served in this process at real time (`MatchService` on a loopback port); a subscriber
in another process (`server.bench.zenoh_subscriber`) measures the pose stream: messages per
wall-clock second, one-way latency (its receive time minus the send time the message carries; one
clock, one machine) and lost sequence numbers. This process measures the share of its loop's
wall time spent encoding and putting messages, and the CPU time it used (all its threads) per
wall-clock second: the cores the match process takes at real time.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from dataclasses import dataclass

from server.wire.session import free_port
from sim.config import check_count, check_range


@dataclass(frozen=True, kw_only=True)
class BenchZenoh:
    """Pose stream rate, latency to another process, and the publishing cost in the match loop."""

    seconds: float = 20.0
    """Measured wall time [s] (after a 2 s warm-up)."""
    rate: float = 60.0
    """Pose stream rate [Hz]."""
    seed: int = 0
    """Match seed."""

    def check(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        check_range("seconds", self.seconds, 1.0, 3600.0)
        check_range("rate", self.rate, 1.0, 1000.0)
        check_count("seed", self.seed, 0, 2**63 - 1)


def run_bench_zenoh(cmd: BenchZenoh) -> int:
    """Serve a match, measure it and the subscriber process, print figures and one JSON line."""
    from server.match_config import MatchConfig
    from server.service import MatchService, ServiceConfig
    from server.wire.session import ZenohConfig, open_session
    from sim.params import MatchParams

    port = free_port()
    endpoint = f"tcp/127.0.0.1:{port}"
    session = open_session(ZenohConfig(listen=(endpoint,)))
    cfg = MatchConfig(seed=cmd.seed, games=10_000, params=MatchParams(realtime_factor=1.0))
    service = MatchService(session, cfg, ServiceConfig(match_id="bench", rate=cmd.rate))
    sub = subprocess.Popen(
        [sys.executable, "-m", "server.bench.zenoh_subscriber", "--connect", endpoint,
         "--match-id", "bench", "--warmup", "2.0", "--seconds", str(cmd.seconds)],
        stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        start = time.monotonic()
        while time.monotonic() - start < 2.0:
            service.update()
        service.publish_seconds = 0.0
        sim0, wall0, ticks0 = service.match.time, time.perf_counter(), service.match.tick_count
        cpu0 = time.process_time()
        while time.monotonic() - start < 2.0 + cmd.seconds and sub.poll() is None:
            service.update()
        wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
        sim, ticks, published = (
            service.match.time - sim0,
            service.match.tick_count - ticks0,
            service.publish_seconds,
        )
        while sub.poll() is None and time.monotonic() - start < 2.0 + cmd.seconds + 30.0:
            service.update()  # Keep serving until the subscriber has its figures.
        out, _ = sub.communicate(timeout=30)
    finally:
        if sub.poll() is None:
            sub.kill()
        service.close()
        session.close()
    stream = json.loads(out.strip().splitlines()[-1])
    summary = {
        "bench": "zenoh",
        "rate_hz": cmd.rate,
        "seconds": round(wall, 2),
        "realtime_factor": round(sim / wall, 3),
        "publish_share": round(published / wall, 4),
        "publish_us_per_tick": round(1e6 * published / max(ticks, 1), 2),
        "match_cpu_cores": round(cpu / wall, 3),
        **stream,
    }
    print(
        f"match loop at {summary['realtime_factor']}x real time: publishing took "
        f"{100 * summary['publish_share']:.2f} % of its wall time (goal < 3 %); the process "
        f"(match loop and Zenoh) used {summary['match_cpu_cores']} of a core (goal < 0.25)"
    )
    print(
        f"subscriber (another process): {stream['messages_per_s']:.1f} state messages/s "
        f"(goal >= 59), latency median {stream['latency_ms_median']:.3f} ms, p99 "
        f"{stream['latency_ms_p99']:.3f} ms (goals < 1 ms, < 5 ms), {stream['lost']} lost; "
        f"{stream['gaps_over_50ms']} gaps over 50 ms (longest {stream['max_gap_ms']} ms: the match "
        "loop stalled)"
    )
    print(json.dumps(summary))
    return 0
