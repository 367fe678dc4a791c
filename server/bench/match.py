"""``spikeball bench match``: the full match against bare ``mj_step`` of the same model, per stage.

A seeded headless match (gravity on, all four arms controlled, the normal `Match`) is played in
chunks of 0.25 s of sim time, each chunk three ways from the same snapshot (`_KINDS`): as
``spikeball run`` plays (`Match.advance`: the real-time factor and the ratio), the same with every
stage timed (the per-stage breakdown, `match_stages`), and tick by tick (the tick times: how long
a tick, a planning step's above all, holds the loop, which the Zenoh service gives a turn of its
own; and their own real-time factor); the three must end in the same state (else a
warning is printed). After every chunk the same compiled model is stepped by
bare ``mj_step`` for as many steps, from a copy of the match's state, so that a change of machine
speed hits the match and its floor alike. What is played is followed by what the Zenoh service
builds to publish it: every event as JSON and a state message at 60 Hz of wall clock (the puts
themselves are measured by ``spikeball bench zenoh``).
"""

from __future__ import annotations

import json
import resource
import statistics
import time
from contextlib import nullcontext
from dataclasses import dataclass

import mujoco
import numpy as np

from server.bench.physics import time_bare_steps
from sim.config import check_count, check_range

_CHUNK = 0.25  # Sim time per chunk [s].
_KINDS = ("plain", "timed", "ticks")
"""The ways each chunk is played, from the same state: as ``spikeball run`` plays
(`Match.advance`), the same with every stage timed, and tick by tick (the tick times)."""
_PIECE = 50  # Ticks per `Match.advance` call, as `spikeball run` plays (publishing follows each).


@dataclass(frozen=True, kw_only=True)
class BenchMatch:
    """Real-time factor of a headless match, its ratio to bare mj_step, stages and tick times."""

    seconds: float = 60.0
    """Sim time played per repetition [s]."""
    seed: int = 0
    """Match seed (every repetition plays the same game)."""
    repeats: int = 1
    """Repetitions, each a new match; the median of each figure is reported."""

    def check(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        check_range("seconds", self.seconds, 0.5, 3600.0)
        check_count("seed", self.seed, 0, 2**63 - 1)
        check_count("repeats", self.repeats, 1, 100)


class _Publisher:
    """What `MatchService` encodes after a tick: its events, and the state at 60 Hz of wall clock."""

    def __init__(self, match, rate: float = 60.0) -> None:
        from server.wire import encode_json, encode_state

        self.match, self.period, self.due, self.seq = match, 1.0 / rate, 0.0, 0
        self._encode_json, self._encode_state = encode_json, encode_state

    def __call__(self, events: list) -> None:
        for event in events:
            self._encode_json(event.to_dict())
        now = time.monotonic()
        if now >= self.due:
            frame = self.match.frame()
            self._encode_state(
                seq=self.seq, time=frame.time, tick=frame.tick, body_pos=frame.body_pos,
                body_wxyz=frame.body_wxyz, ball_pos=frame.ball_pos, ball_vel=frame.ball_vel,
                sent=time.time(),
            )  # fmt: skip
            self.seq += 1
            self.due = max(self.due + self.period, now - self.period)


def _bare_seconds(model, scratch, source, steps: int) -> float:
    """Wall time of `steps` bare ``mj_step`` calls on `scratch`, started from a copy of `source`."""
    mujoco.mj_copyData(scratch, model, source)
    return time_bare_steps(model, scratch, steps)


def _play_chunk(kind: str, match, n: int, publisher, timer, ticks: list, wall: dict) -> int:
    """Play `n` ticks of `match` the way `kind` says (see `_KINDS`); the events played."""
    from server.bench.match_stages import timed_stages

    n_events, start = 0, time.perf_counter()
    if kind == "ticks":
        for _ in range(n):
            t0 = time.perf_counter()
            events = match.tick()
            publisher(events)
            ticks.append(time.perf_counter() - t0)
            n_events += len(events)
    else:
        with timed_stages(match, timer) if kind == "timed" else nullcontext():
            advance, publish = match.advance, publisher
            if kind == "timed":
                publish = timer.wrap("publishing", publisher)
            for done in range(0, n, _PIECE):
                events = advance(min(_PIECE, n - done))
                publish(events)
                n_events += len(events)
    wall[kind] += time.perf_counter() - start
    return n_events


def measure_match(cmd: BenchMatch) -> dict:
    """Play one repetition; its figures (the keys of the JSON line)."""
    from server.bench.match_stages import StageTimer
    from server.match import Match, MatchConfig
    from sim.params import MatchParams

    match = Match(MatchConfig(seed=cmd.seed, games=10_000, params=MatchParams(gravity=True)))
    model, period = match.physics.model, match.physics.model.opt.timestep * match.cfg.substeps
    scratch = mujoco.MjData(model)
    publisher, timer = _Publisher(match), StageTimer()
    total = round(cmd.seconds / period)
    chunk = max(1, round(_CHUNK / period))
    ticks: list[float] = []
    wall = dict.fromkeys((*_KINDS, "bare"), 0.0)
    sim = dict.fromkeys((*_KINDS, "bare"), 0.0)
    n_events, differ, played = 0, 0, 0
    while played < total:
        while match.strategy.busy:  # A snapshot would miss the planning under way.
            match.tick()
            played += 1
        n = min(chunk, total - played)
        if n <= 0:
            break
        start_snap, ends = match.snapshot(), set()
        for kind in _KINDS:  # The same chunk of the game each way, from the same state.
            if kind != _KINDS[0]:
                match.restore(start_snap)
                match.history.truncate_after(start_snap.tick - 1)
            events = _play_chunk(kind, match, n, publisher, timer, ticks, wall)
            ends.add(
                (match.tick_count, len(match.events), match.physics.snapshot().state.tobytes())
            )
        n_events += events
        differ += len(ends) > 1
        sim_seconds = match.time - start_snap.physics.time
        for kind in _KINDS:
            sim[kind] += sim_seconds
        played += n
        steps = n * match.cfg.substeps
        wall["bare"] += _bare_seconds(model, scratch, match.physics.data, steps)
        sim["bare"] += steps * model.opt.timestep
    if differ:
        print(f"warning: {differ} chunks played differently one way than another")
    rtf, tick_rtf = sim["plain"] / wall["plain"], sim["ticks"] / wall["ticks"]
    bare_rtf = sim["bare"] / wall["bare"]
    timed_ms = max(sim["timed"], 1e-9) * 1e3
    stages = {s: round(t * 1e6 / timed_ms, 1) for s, t in timer.seconds.items()}
    tick_ms = np.asarray(ticks) * 1e3
    return {
        "realtime_factor": round(rtf, 3),
        "bare_steps_per_s": round(bare_rtf / model.opt.timestep),
        "bare_realtime_factor": round(bare_rtf, 2),
        "ratio_to_bare": round(rtf / bare_rtf, 4),
        "tick_realtime_factor": round(tick_rtf, 3),
        "tick_ratio_to_bare": round(tick_rtf / bare_rtf, 4),
        "us_per_sim_ms": {
            **stages,
            "total": round(sum(timer.seconds.values()) * 1e6 / timed_ms, 1),
        },
        "tick_ms_median": round(float(np.median(tick_ms)), 3),
        "tick_ms_p999": round(float(np.percentile(tick_ms, 99.9)), 2),
        "tick_ms_max": round(float(tick_ms.max()), 2),
        "ticks_over_10ms": int((tick_ms > 10.0).sum()),
        "events": n_events,
        "points": sum(sum(s) for s in (*match.scores, match.referee.score)),
    }


def _median_of(runs: list[dict]) -> dict:
    """Each figure's median over the repetitions (the stage breakdown stage by stage)."""
    out: dict = {}
    for key, value in runs[0].items():
        if isinstance(value, dict):
            out[key] = {s: statistics.median(r[key][s] for r in runs) for s in value}
        else:
            out[key] = statistics.median(r[key] for r in runs)
    return out


def run_bench_match(cmd: BenchMatch) -> int:
    """Play `cmd.repeats` matches, print the figures and one JSON line."""
    runs = []
    for k in range(cmd.repeats):
        runs.append(measure_match(cmd))
        r = runs[-1]
        print(f"run {k + 1}/{cmd.repeats}: {cmd.seconds:g} sim-s at {r['realtime_factor']:.2f}x "
              f"real time; bare mj_step {r['bare_steps_per_s']:,} steps/s "
              f"({r['bare_realtime_factor']:.1f}x); ratio {r['ratio_to_bare']:.3f} (tick by tick "
              f"{r['tick_ratio_to_bare']:.3f})")  # fmt: skip
    if len({(r["events"], r["points"]) for r in runs}) > 1:
        print("warning: the repetitions played different games")
    med = _median_of(runs)
    print(f"median of {cmd.repeats}: real-time factor {med['realtime_factor']:.2f}, floor "
          f"{med['bare_realtime_factor']:.1f} ({med['bare_steps_per_s']:,.0f} steps/s), "
          f"ratio {med['ratio_to_bare']:.3f}; tick by tick {med['tick_realtime_factor']:.2f}x, "
          f"ratio {med['tick_ratio_to_bare']:.3f}")  # fmt: skip
    print("us per sim ms: " + ", ".join(f"{s} {v:.1f}" for s, v in med["us_per_sim_ms"].items()))
    print(f"tick wall time: median {med['tick_ms_median']:.2f} ms, 99.9th percentile "
          f"{med['tick_ms_p999']:.1f} ms, max {med['tick_ms_max']:.1f} ms, "
          f"{med['ticks_over_10ms']:g} ticks over 10 ms")  # fmt: skip
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # Linux: kB.
    print(f"peak memory (max RSS): {peak_mb:.0f} MB")
    print(json.dumps({
        "bench": "match", "seed": cmd.seed, "sim_seconds": cmd.seconds, "repeats": cmd.repeats,
        **med, "peak_rss_mb": round(peak_mb, 1), "runs": runs,
    }))  # fmt: skip
    return 0
