"""The arm driver: the four arms' current joint plans turned into joint torques every substep.

Every physics substep (between ``mj_step1`` and ``mj_step2``, see `sim.Physics.step`)::

    plans --PaddleTracker--> paddle targets (pose, velocity, acceleration, posture)
          --OperationalSpaceController--> joint torques (4, 7)

The driver owns the Pinocchio kinematics of the four arms, the tracker and the controller; the
strategy only decides which plans the arms follow (it plans with the driver's kinematics model).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from control.arm.joint_plan import JointPlan
from control.arm.osc import OperationalSpaceController, OscConfig
from control.arm.tracker import PaddleTracker
from control.kinematics import ArenaKinematics
from sim import Physics


class ArmDriver:
    """Joint torques of all four arms from their joint plans, one batched step per substep."""

    def __init__(self, physics: Physics, osc: OscConfig | None = None) -> None:
        self.physics = physics
        self.kin = ArenaKinematics(physics.model, physics.cfg)
        """Pinocchio model of the four arms (shared with the planner, which runs between ticks)."""
        self.osc = OperationalSpaceController(self.kin, osc)
        self.targets = self.osc.build_targets()
        """Paddle targets of the last substep."""
        self.tracker = PaddleTracker(self.kin)
        self.plans: Sequence[JointPlan] = ()
        """The plans the arms follow (set by the match after every decision)."""

    def compute_torques(self) -> np.ndarray:
        """Joint torques for the current state and plans, shape (4, 7) [N m] (reused buffer).

        Raises whatever the controller raises on non-finite values; the caller voids the rally.
        """
        physics = self.physics
        self.tracker.update_targets(self.plans, physics.data.time, self.targets)
        return self.osc.update_from_physics(physics, self.targets)

    def update_plans(self, plans: Sequence[JointPlan]) -> None:
        """Follow `plans` from the next substep on."""
        self.plans = plans

    def reset(self, plans: Sequence[JointPlan]) -> None:
        """Follow `plans`, replaced wholesale (after a restore): no cached hold is reused."""
        self.plans = plans
        self.tracker.reset()
