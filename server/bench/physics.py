"""``spikeball bench physics``: steps per second of the bare arena, with and without joint PD;
with ``--processes N``, also the bare rate of N processes stepping at once against one alone: how
much N cores of this machine give for independent work (the ceiling of ``spikeball run --jobs N``).
"""

from __future__ import annotations

import json
import multiprocessing
import queue as queues
import statistics
import time
from dataclasses import dataclass

import mujoco

from sim.config import check_count


@dataclass(frozen=True, kw_only=True)
class BenchPhysics:
    """Steps per second of the bare arena: four arms holding the ready pose under joint PD."""

    steps: int = 5000
    """Physics steps per repetition."""
    repeats: int = 7
    """Repetitions; the median is reported."""
    processes: int = 1
    """Above 1: also step bare arenas in this many processes at once, `repeats` times, each
    after a run of one process alone (`steps` x 40 steps per process and run)."""

    def check(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        check_count("steps", self.steps, 1, 10_000_000)
        check_count("repeats", self.repeats, 1, 1000)
        check_count("processes", self.processes, 1, 64)


def time_bare_steps(model: mujoco.MjModel, data: mujoco.MjData, steps: int) -> float:
    """Wall time of `steps` bare ``mj_step`` calls on `data` [s] (every bench's floor)."""
    step = mujoco.mj_step
    start = time.perf_counter()
    for _ in range(steps):
        step(model, data)
    return time.perf_counter() - start


def _bare_rate(steps: int, start=None, out=None) -> float:
    """Bare ``mj_step`` rate of a fresh arena [steps/s], timed after `start` (a barrier) is
    passed; put in `out` (a queue) too when given."""
    from sim import Physics

    physics = Physics()
    physics.set_ball((0.0, 0.0, 1.0))
    time_bare_steps(physics.model, physics.data, min(steps, 1000))  # Warm up.
    physics.reset()
    if start is not None:
        start.wait()
    rate = steps / time_bare_steps(physics.model, physics.data, steps)
    if out is not None:
        out.put(rate)
    return rate


def _take(queue, worker, seconds: float = 600.0) -> float:
    """The next rate in `queue`; a worker that died or hangs is an error, not a wait forever."""
    try:
        return queue.get(timeout=seconds)
    except queues.Empty:
        raise RuntimeError(
            f"a stepping process gave no rate within {seconds:g} s (exit code {worker.exitcode})"
        ) from None


def measure_parallel(steps: int, processes: int) -> tuple[float, float]:
    """One process alone, then `processes` at once from one barrier: the rate of the one and the
    summed rate of the many [steps/s]."""
    ctx = multiprocessing.get_context("spawn")
    alone = ctx.Queue()
    one = ctx.Process(target=_bare_rate, args=(steps, None, alone))
    one.start()
    single = _take(alone, one)
    one.join()
    start, out = ctx.Barrier(processes), ctx.Queue()
    workers = [ctx.Process(target=_bare_rate, args=(steps, start, out)) for _ in range(processes)]
    for worker in workers:
        worker.start()
    total = sum(_take(out, worker) for worker in workers)
    for worker in workers:
        worker.join()
    return single, total


def run_bench_physics(cmd: BenchPhysics) -> int:
    """Time `cmd.steps` substeps of (joint PD + `Physics.step`) and of bare ``mj_step``."""
    from control.arm import JointPD
    from sim import Physics

    physics = Physics()
    pd = JointPD(physics)
    physics.set_ball((0.0, 0.0, 1.0))
    loop_rates, bare_rates = [], []
    for _ in range(cmd.repeats):
        physics.reset()
        start = time.perf_counter()
        for _ in range(cmd.steps):
            physics.step(1, control=pd.compute)
        loop_rates.append(cmd.steps / (time.perf_counter() - start))
        physics.reset()
        bare_rates.append(cmd.steps / time_bare_steps(physics.model, physics.data, cmd.steps))
    loop = statistics.median(loop_rates)
    bare = statistics.median(bare_rates)
    dt = physics.model.opt.timestep
    print(
        f"arena: nq={physics.model.nq} nv={physics.model.nv} ngeom={physics.model.ngeom}, dt={dt * 1e3:g} ms"
    )
    print(
        f"joint PD + Physics.step: {loop:,.0f} steps/s (median of {cmd.repeats}), real-time factor {loop * dt:.1f}"
    )
    print(f"bare mj_step (no control): {bare:,.0f} steps/s, real-time factor {bare * dt:.1f}")
    summary = {
        "bench": "physics",
        "steps_per_s_pd": round(loop),
        "steps_per_s_bare": round(bare),
        "realtime_factor_pd": round(loop * dt, 2),
        "us_per_step_pd": round(1e6 / loop, 2),
        "timestep": dt,
    }
    if cmd.processes > 1:
        n = cmd.processes
        pairs = [measure_parallel(40 * cmd.steps, n) for _ in range(cmd.repeats)]
        speedups = [total / single for single, total in pairs]
        print(
            f"bare mj_step in {n} processes at once: {statistics.median(speedups):.2f}x the rate "
            f"of one alone (median of {cmd.repeats}; each: "
            f"{', '.join(f'{x:.2f}' for x in speedups)}): the ceiling of `--jobs {n}` here"
        )
        summary |= {
            "processes": n,
            "parallel_speedup": round(statistics.median(speedups), 3),
            "parallel_speedups": [round(x, 3) for x in speedups],
            "steps_per_s_one_alone": [round(single) for single, _ in pairs],
            "steps_per_s_all_at_once": [round(total) for _, total in pairs],
        }
    print(json.dumps(summary))
    return 0
