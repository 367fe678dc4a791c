"""The subscriber process of ``spikeball bench zenoh``: measures a match's pose stream and prints
one JSON line (messages per second, one-way latency from the send time each message carries,
lost sequence numbers)."""

from __future__ import annotations

import argparse
import json
import statistics
import threading
import time

import numpy as np


def _subscribe(endpoint: str, match_id: str, warmup: float, seconds: float) -> dict:
    """The subscriber process: measure the pose stream for `seconds` after `warmup` [s]."""
    from server.wire.codec import decode_state
    from server.wire.keys import MatchKeys
    from server.wire.session import ZenohConfig, open_session

    received: list[tuple[float, float, int]] = []
    lock = threading.Lock()

    def on_state(sample) -> None:
        now = time.time()
        message = decode_state(sample.payload.to_bytes())
        with lock:
            received.append((now, message.sent, message.seq))

    with open_session(ZenohConfig(connect=(endpoint,))) as session:
        sub = session.declare_subscriber(MatchKeys(match_id).state, on_state)
        time.sleep(warmup)
        with lock:
            received.clear()
        t0 = time.time()
        time.sleep(seconds)
        t1 = time.time()
        sub.undeclare()
    window = [r for r in received if t0 <= r[0] <= t1]
    latencies = sorted(1e3 * (recv - sent) for recv, sent, _ in window)
    seqs = [seq for _, _, seq in window]
    lost = (seqs[-1] - seqs[0] + 1 - len(set(seqs))) if seqs else 0
    return {
        "messages": len(window),
        "messages_per_s": round(len(window) / (t1 - t0), 2),
        "latency_ms_median": round(statistics.median(latencies), 4) if latencies else None,
        "latency_ms_p99": round(latencies[int(0.99 * (len(latencies) - 1))], 4)
        if latencies
        else None,
        "latency_ms_max": round(latencies[-1], 4) if latencies else None,
        "lost": lost,
        "max_gap_ms": round(1e3 * max(np.diff([r[0] for r in window]), default=0.0), 1),
        "gaps_over_50ms": int(np.count_nonzero(np.diff([r[0] for r in window]) > 0.05)),
    }


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--connect", required=True)
    parser.add_argument("--match-id", required=True)
    parser.add_argument("--warmup", type=float, default=2.0)
    parser.add_argument("--seconds", type=float, default=20.0)
    args = parser.parse_args()
    print(json.dumps(_subscribe(args.connect, args.match_id, args.warmup, args.seconds)))
