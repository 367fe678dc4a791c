"""``spikeball bench bounce``: restitution of the net and of a paddle, measured by drops."""

from __future__ import annotations

import json
from dataclasses import dataclass

from sim.config import check_range

PADDLE_UP_Q = (0.0, 0.9, 0.0, -0.7214, -1.57, 1.6, 2.4)
"""A pose of an arm whose paddle faces straight up (for paddle drop tests) [rad]."""


@dataclass(frozen=True, kw_only=True)
class BenchBounce:
    """Restitution of the net, a paddle and the ground, measured by drops in the full arena."""

    paddle_drop: float = 0.5
    """Drop height above the paddle face [m]."""

    def check(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        check_range("paddle_drop", self.paddle_drop, 0.05, 2.0)


def run_bench_bounce(cmd: BenchBounce) -> int:
    """Drop the ball on the net (official 5 ft test), on robot 0's paddle held up, on the ground."""
    import math

    from control.arm import JointPD
    from sim import ContactKind, Physics, paddle_site_name
    from sim.drop_test import measure_rebound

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
