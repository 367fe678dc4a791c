"""``spikeball bench physics``: steps per second of the bare arena, with and without joint PD."""

from __future__ import annotations

import json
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

    def check(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        check_count("steps", self.steps, 1, 10_000_000)
        check_count("repeats", self.repeats, 1, 1000)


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
        m, d = physics.model, physics.data
        start = time.perf_counter()
        for _ in range(cmd.steps):
            mujoco.mj_step(m, d)
        bare_rates.append(cmd.steps / (time.perf_counter() - start))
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
    print(json.dumps(summary))
    return 0
