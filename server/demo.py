"""A short headless demo: the arms hold their ready pose while a ball bounces on the net."""

from __future__ import annotations

import time
from dataclasses import dataclass

from sim.config import check_range


@dataclass(frozen=True, kw_only=True)
class Demo:
    """Drop a ball onto the net with all four arms holding the ready pose; print what happens."""

    seconds: float = 3.0
    """Simulated time [s]."""
    drop_height: float = 1.524
    """Height of the ball's bottom above the ground at release [m] (official 5 ft test)."""

    def check(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        check_range("seconds", self.seconds, 0.001, 600.0)
        check_range("drop_height", self.drop_height, 0.3, 5.0)


def run_demo(cmd: Demo) -> int:
    """Run the demo and print each contact and the bounce height."""
    from control.arm import JointPD
    from sim import ContactKind, Physics

    physics = Physics()
    pd = JointPD(physics)
    radius = physics.cfg.ball.radius
    physics.set_ball((0.0, 0.0, cmd.drop_height + radius))
    steps = round(cmd.seconds / physics.model.opt.timestep)
    peak, left_net, printed = 0.0, False, 0
    start = time.perf_counter()
    for _ in range(steps):
        result = physics.step(1, control=pd.compute)
        for event in result.events:
            if event.begin and printed < 6:
                who = f" robot {event.robot}" if event.robot is not None else ""
                print(f"t={event.time:6.3f} s  ball touches {event.kind.name.lower()}{who}")
                printed += 1
            left_net = left_net or (event.kind == ContactKind.NET and not event.begin)
        if left_net and physics.ball_vel()[2] > 0:
            peak = max(peak, physics.ball_pos()[2] - radius)
    wall = time.perf_counter() - start
    rebound = peak - physics.cfg.net.height
    print(f"first rebound off the net: ball bottom {rebound:.3f} m above the net surface")
    print(f"{cmd.seconds:g} s simulated in {wall:.2f} s wall ({cmd.seconds / wall:.1f}x real time)")
    print("next: `spikeball model --out arena.xml` writes the arena for MuJoCo's viewer")
    return 0
