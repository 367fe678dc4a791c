"""Seeded test balls shared by the strike benchmarks: drops onto the net, balls off the net."""

from __future__ import annotations

import math

import numpy as np

from control.ball.flight import FlightConfig
from sim.config import ArenaConfig

SPIKE_TIME = 0.3
"""Flight time of the benchmarks' spikes [s] (the match's: `StrategyConfig.spike_time`)."""
PASS_TIME = 0.6
"""Preferred flight time of the benchmarks' passes [s] (the match's: `StrategyConfig.pass_time`)."""
AIM_NOISE = 0.005
"""Aim noise of the benchmarks' spike and pass targets [m] (the match's: `MatchParams.aim_noise`)."""


def compute_drop_cases(rng, grav: bool, n: int, cfg: ArenaConfig):
    """Balls that hit the net and stay clear of the arms and ground for 1 s."""
    h, r = cfg.net.height, cfg.ball.radius
    for _ in range(n):
        if grav:
            pos = np.r_[rng.uniform(-0.15, 0.15, 2), rng.uniform(1.0, 1.6)]
            vel = np.r_[rng.uniform(-0.3, 0.3, 2), rng.uniform(-2.0, 0.5)]
        else:
            hit = np.r_[rng.uniform(-0.3, 0.3, 2), h + r]
            d = np.r_[rng.uniform(-0.4, 0.4, 2), 1.0]
            speed = rng.uniform(1.0, 6.0)
            vel = -speed * d / np.linalg.norm(d)
            pos = hit - vel * rng.uniform(0.05, 0.3)
        yield pos, vel


def compute_incoming(rng, zone, factor: float, flight: FlightConfig):
    """A ball just off the net heading into `zone`, at `factor` times the nominal speed."""
    c = np.asarray(zone.center)
    toward_net = -c / np.linalg.norm(c)
    a = rng.uniform(-0.5, 0.5)
    d = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]]) @ toward_net
    aim = np.r_[c + rng.uniform(0.45, 0.65) * d, rng.uniform(0.45, 0.75)]
    start = np.r_[rng.uniform(-0.2, 0.2, 2), flight.net_height + flight.ball_radius + 0.02]
    T = 0.45 / factor
    vel = (aim - start) / T - 0.5 * flight.g_vec * T
    return start, vel - 0.5 * flight.timestep * flight.g_vec


def compute_case_target(kind: str, robot: int, hit_guess, *, zones, net, flight: FlightConfig,
                        rng) -> tuple[np.ndarray, float]:  # fmt: skip
    """Target and flight time [s] of a benchmark's spike (toward the opponents) or pass (to the
    partner) struck by `robot` near `hit_guess` [m]."""
    from control.ball.aim import compute_pass_target, compute_spike_target
    from sim.constants import opponents, partner

    if kind == "spike":
        target = compute_spike_target(
            hit_guess, opponents=[zones[j] for j in opponents(robot)], net=net, flight=flight,
            rng=rng, flight_time=SPIKE_TIME, aim_noise=AIM_NOISE,
        )  # fmt: skip
        return target, SPIKE_TIME
    return compute_pass_target(
        partner=zones[partner(robot)], flight=flight, rng=rng, flight_time=PASS_TIME,
        aim_noise=AIM_NOISE,
    )  # fmt: skip
