"""Benchmarks (``spikeball bench NAME``): measured figures, printed as text and one JSON line."""

from __future__ import annotations

import json
import statistics
import time
from dataclasses import dataclass

import mujoco

PADDLE_UP_Q = (0.0, 0.9, 0.0, -0.7214, -1.57, 1.6, 2.4)
"""A pose of an arm whose paddle faces straight up (for paddle drop tests) [rad]."""


@dataclass(frozen=True, kw_only=True)
class BenchPhysics:
    """Steps per second of the bare arena: four arms holding the ready pose under joint PD."""

    steps: int = 5000
    """Physics steps per repetition."""
    repeats: int = 7
    """Repetitions; the median is reported."""


def run_bench_physics(cmd: BenchPhysics) -> int:
    """Time `cmd.steps` substeps of (joint PD + `Physics.step`) and of bare ``mj_step``."""
    from control import JointPD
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


@dataclass(frozen=True, kw_only=True)
class BenchBounce:
    """Restitution of the net, a paddle and the ground, measured by drops in the full arena."""

    paddle_drop: float = 0.5
    """Drop height above the paddle face [m]."""


def run_bench_bounce(cmd: BenchBounce) -> int:
    """Drop the ball on the net (official 5 ft test), on robot 0's paddle held up, on the ground."""
    import math

    from control import JointPD
    from sim import ContactKind, Physics, paddle_site_name
    from sim.restitution import measure_rebound

    physics = Physics()
    cfg = physics.cfg
    radius, net_top = cfg.ball.radius, cfg.net.height
    peak = measure_rebound(physics, (0.0, 0.0, 1.524 + radius), ContactKind.NET)
    net_rebound = peak - radius - net_top
    net_e = math.sqrt(net_rebound / (1.524 - net_top))
    physics.reset()
    physics.set_arm_q(0, PADDLE_UP_Q)
    pd = JointPD(physics)
    pd.target[0] = PADDLE_UP_Q
    face = physics.data.site(paddle_site_name(0)).xpos.copy()
    peak = measure_rebound(
        physics, face + (0, 0, radius + cmd.paddle_drop), ContactKind.PADDLE, control=pd.compute
    )
    face_z = physics.data.site(paddle_site_name(0)).xpos[2]
    paddle_e = math.sqrt(max(0.0, peak - radius - face_z) / cmd.paddle_drop)
    print(
        f"net: ball dropped from 1.524 m rebounds {net_rebound:.3f} m above the net surface "
        f"(official ~0.508 m), restitution {net_e:.3f} (config {cfg.net.restitution})"
    )
    print(
        f"paddle: dropped {cmd.paddle_drop} m onto robot 0's paddle held by joint PD, "
        f"restitution {paddle_e:.3f} (config {cfg.paddle.restitution})"
    )
    summary = {
        "bench": "bounce",
        "net_rebound_m": round(net_rebound, 4),
        "net_restitution": round(net_e, 4),
        "paddle_restitution": round(paddle_e, 4),
    }
    print(json.dumps(summary))
    return 0
