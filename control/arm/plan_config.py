"""Margins, budgets and durations of the joint-space planner (`control.arm.planner`)."""

from __future__ import annotations

from dataclasses import dataclass, field

from control.arm.ik import IkConfig
from control.kinematics import NQ
from sim.config import PaddleConfig

_ACC = (45.0, 22.5, 30.0, 37.5, 45.0, 60.0, 60.0)


@dataclass(frozen=True, kw_only=True)
class ArmPlanConfig:
    """Margins, budgets and durations of the joint-space planner."""

    ik: IkConfig = field(default_factory=IkConfig)
    """Inverse kinematics of the strike pose."""
    two_sided: bool = True
    """Strike with either face of the disk (the same geom): the back one when the front one
    cannot make the strike."""
    paddle_thickness: float = PaddleConfig().thickness
    """Disk thickness, to place the back face [m] (`sim.PaddleConfig.thickness`)."""
    max_pos_residual: float = 2e-3
    """Largest inverse-kinematics position error of an accepted strike pose [m]."""
    max_angle_residual: float = 0.02
    """Largest inverse-kinematics normal error of an accepted strike pose [rad]."""
    max_vel_residual: float = 0.02
    """Largest error of the contact joint velocity's paddle twist [m/s, rad/s]."""
    max_tilt_rate: float = 2.0
    """Largest angular velocity of the face normal at contact [rad/s], used only when the
    joint speeds need it (the normal turns ~0.3 deg in a 3 ms contact at 2 rad/s). The spin
    about the normal is always free: it does not move the face centre."""
    speed_margin: float = 0.9
    """Planned joint speeds stay below this fraction of the speed limits."""
    acc_limits: tuple[float, ...] = _ACC
    """Joint acceleration budget of strikes, joints 1-7 [rad/s^2]: three times the Panda
    datasheet's; the torque check (inverse dynamics) is what bounds the arm."""
    torque_margin: float = 0.85
    """Inverse-dynamics torques stay below this fraction of the torque limits (the rest is
    left to feedback)."""
    limit_margin: float = 0.05
    """The plan stays this far inside the joint position limits [rad]."""
    min_lead_time: float = 0.1
    """Shortest time from now to contact [s]."""
    follow_min: float = 0.15
    """Shortest follow-through (deceleration after contact) [s]."""
    follow_max: float = 0.5
    """Longest follow-through [s]."""
    follow_acc_fraction: float = 0.6
    """Fraction of the acceleration budget used to decelerate after contact."""
    move_speed_fraction: float = 0.6
    """Fraction of the speed limits used by moves (return to ready, anticipation)."""
    move_acc_fraction: float = 0.4
    """Fraction of the acceleration budget used by moves."""
    min_move_time: float = 0.2
    """Shortest move [s]."""
    check_dt: float = 0.02
    """Spacing of the limit checks along a plan [s]."""
    max_candidates: int = 3
    """Strike poses (best first) tried before giving up."""
    approach_rounds: int = 1
    """Rounds of the min-max contact velocity (`control.arm.contact_velocity`) tried per strike
    pose when the pseudo-inverse candidates leave the approach over budget (0: never)."""
    approach_max_ratio: float = 2.0
    """The min-max contact velocity is tried only when the pseudo-inverse candidates' best
    approach is within this factor of its budget (beyond it, the pose itself is too far)."""

    def __post_init__(self) -> None:
        if len(self.acc_limits) != NQ or not all(a > 0 for a in self.acc_limits):
            raise ValueError(f"`acc_limits` must be {NQ} values > 0, got {self.acc_limits!r}")
        for name in ("speed_margin", "torque_margin", "follow_acc_fraction"):
            if not 0 < getattr(self, name) <= 1:
                raise ValueError(f"`{name}` must be in (0, 1], got {getattr(self, name)!r}")
