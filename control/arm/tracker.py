"""Joint plans to operational-space targets: what the OSC tracks while an arm follows a plan.

For each arm with a plan, at the plan's reference ``(q_d, dq_d, ddq_d)``::

    pos, rot = FK(q_d)                 face centre and orientation
    vel      = J(q_d) dq_d             linear; angular velocity
    acc      = J(q_d) ddq_d + Jdot dq_d
    posture  = q_d                     the null-space posture follows the plan too

The arms' kinematics at the reference state come from `ArenaKinematics.update_kinematics`, into
preallocated buffers.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from control.arm.joint_plan import JointPlan
from control.arm.paddle_targets import PaddleTargets
from control.kinematics import NQ, ArenaKinematics
from sim import NUM_ROBOTS


class PaddleTracker:
    """Turns the four arms' joint plans into operational-space targets every control step.

    Shares `kin` with the controller: `update_targets` overwrites the kinematics' per-step
    buffers (Jacobians, poses, ...) with the reference state's; the controller recomputes them
    from the measured state in its own update.
    """

    def __init__(self, kin: ArenaKinematics) -> None:
        self.kin = kin
        self._ref = np.zeros((3, NUM_ROBOTS, NQ))  # q_d, dq_d, ddq_d of every arm
        self._ref[0] = kin.ready_q
        self._q, self._dq, self._ddq = self._ref[0], self._ref[1], self._ref[2]
        self._vel = np.zeros((NUM_ROBOTS, 6, 1))
        self._acc = np.zeros((NUM_ROBOTS, 6, 1))
        self._dq_col = self._dq[:, :, None]
        self._ddq_col = self._ddq[:, :, None]
        self._vel_rows, self._acc_rows = self._vel[:, :, 0], self._acc[:, :, 0]
        self._arm_refs = [self._ref[:, r] for r in range(NUM_ROBOTS)]  # (3, 7) views
        self._rows: list[int] = []
        self._held: list[JointPlan | None] = [None] * NUM_ROBOTS  # Final holds in the targets,
        self._ref_held: list[JointPlan | None] = [None] * NUM_ROBOTS  # and in the reference.

    def reset(self) -> None:
        """Forget which holds are already written (after the plans were replaced wholesale)."""
        self._held = [None] * NUM_ROBOTS
        self._ref_held = [None] * NUM_ROBOTS

    @property
    def reference(self) -> np.ndarray:
        """Last reference ``(q_d, dq_d, ddq_d)`` of every arm, shape (3, 4, 7) (a view)."""
        return self._ref

    def update_reference(self, plans: Sequence[JointPlan], t: float) -> None:
        """Set the `reference` of every arm that has a plan in `plans` to the plan at `t` [s],
        without the targets (a joint-space law's step): the next `update_targets` still
        computes every arm's targets from its plan."""
        refs, held = self._arm_refs, self._ref_held
        for plan in plans:
            r = plan.robot
            if t >= plan.t_end:
                if held[r] is plan:
                    continue  # Holding still: its final reference is already written.
                held[r] = plan
            else:
                held[r] = None
            plan.sample_into(t, refs[r])

    def update_targets(
        self,
        plans: Sequence[JointPlan],
        t: float,
        targets: PaddleTargets,
        arms: Sequence[int] | None = None,
    ) -> None:
        """Set the targets of every arm that has a plan in `plans` (of those in `arms`, default
        all) to its reference at `t` [s].

        Arms without a plan keep their targets. Plans are identified by their `robot`; a later
        plan for the same robot wins.
        """
        refs, kin = self._arm_refs, self.kin
        rows = self._rows
        rows.clear()
        held = self._held
        for plan in plans:
            r = plan.robot
            if arms is not None and r not in arms:
                continue
            if t >= plan.t_end:
                if held[r] is plan:
                    continue  # Holding still: its targets are already set.
                held[r] = plan
            else:
                held[r] = None
            plan.sample_into(t, refs[r])
            rows.append(r)
        if not rows:
            return
        kin.update_kinematics(self._q, self._dq, rows)  # Only the rows' targets are used.
        np.matmul(kin.jacobian, self._dq_col, out=self._vel)
        np.matmul(kin.jacobian, self._ddq_col, out=self._acc)
        vel, acc = self._vel_rows, self._acc_rows
        np.add(acc, kin.bias_acc, out=acc)
        if len(rows) == NUM_ROBOTS:
            targets.pos[:] = kin.paddle_pos
            targets.rot[:] = kin.paddle_rot
            targets.vel[:] = vel
            targets.acc[:] = acc
            targets.posture[:] = self._q
            targets.clamped[:] = False
            return
        for r in rows:
            targets.pos[r] = kin.paddle_pos[r]
            targets.rot[r] = kin.paddle_rot[r]
            targets.vel[r] = vel[r]
            targets.acc[r] = acc[r]
            targets.posture[r] = self._q[r]
            targets.clamped[r] = False
