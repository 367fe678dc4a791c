"""Former home of the spike and pass targets, now in `control.ball.aim`.

Kept only until `control.strategy` calls `control.ball.aim` directly; then delete this module.
"""

from __future__ import annotations

from dataclasses import dataclass

from control.ball import aim


@dataclass(frozen=True, kw_only=True)
class TargetConfig(aim.TargetConfig):
    """`aim.TargetConfig` plus the caller's flight times and aim noise, as the strategy passes them."""

    aim_noise: float
    """Standard deviation of the horizontal aim error [m]."""
    spike_time: float | None = None
    """Flight time of a spike [s] (needed by `compute_spike_target`)."""
    pass_time: float | None = None
    """Preferred pass flight time [s] (needed by `compute_pass_target`)."""


def compute_spike_target(hit_pos, *, opponents, net, flight, rng, cfg: TargetConfig):
    """`aim.compute_spike_target` with the flight time and aim noise of `cfg`: ``(target, T)``."""
    assert cfg.spike_time is not None
    target = aim.compute_spike_target(
        hit_pos, opponents=opponents, net=net, flight=flight, rng=rng,
        flight_time=cfg.spike_time, aim_noise=cfg.aim_noise, cfg=cfg,
    )  # fmt: skip
    return target, cfg.spike_time


def compute_pass_target(
    *, partner, flight, rng, partner_paddle=None, timing=None, cfg: TargetConfig
):
    """`aim.compute_pass_target` with the flight time and aim noise of `cfg`."""
    assert cfg.pass_time is not None
    return aim.compute_pass_target(
        partner=partner, flight=flight, rng=rng, flight_time=cfg.pass_time,
        aim_noise=cfg.aim_noise, partner_paddle=partner_paddle, timing=timing, cfg=cfg,
    )  # fmt: skip
