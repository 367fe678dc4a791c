"""The arm driver: the four arms' current joint plans turned into joint torques at the control rate.

At the control rate (`ControlRate`: every 10th physics step, 100 Hz; between ``mj_step1`` and
``mj_step2``, see `sim.Physics.step`), one of two laws for each arm:

- near the arm's own strike contact (`ControlRate.osc_window`: from 0.25 s before its contact to
  0.05 s after it), operational-space control of its paddle::

      plan --PaddleTracker--> paddle target (pose, velocity, acceleration, posture)
           --OperationalSpaceController--> joint torques tau (7,)

- otherwise (the moves to, from and between strikes, and every other arm while one strikes),
  joint-space computed torque on the plans from MuJoCo's own dynamics
  (`control.arm.computed_torque`): ``tau = M(q) ddq_d + h(q, dq)`` (less the passive joint
  forces), the feedback coming from the joint servos below; a fraction of the cost.

Between two computations there is joint feedback at every physics step inside MuJoCo
(`sim.servos.JointServos`): each joint's servo references start at the plan's reference
``(q_d, dq_d)`` and ramp at its speed and acceleration (the position at the mean speed over the
period). With the operational-space law the joint torque is ::

    tau + kp ((q_d(t) - q(t)) - (q_d(t_k) - q(t_k))) + kv ((dq_d(t) - dq(t)) - (dq_d(t_k) - dq(t_k)))

with ``q_d(t)`` the ramped references: the law's torque at ``t_k``, corrected for how the arm
strays from the plan since (the motor gets ``tau`` minus the servos' torque at ``t_k``). With
computed torque it is ``tau + kp (q_d(t) - q(t)) + kv (dq_d(t) - dq(t))``.

The driver owns the Pinocchio kinematics of the four arms, the tracker and the controllers; the
strategy only decides which plans the arms follow (it plans with the driver's kinematics model).
Which law runs is a function of the sim time and the plans alone, so a replay is exact.

If a controller fails (for instance `NonFiniteControl`: a NaN or infinity anywhere in its
inputs), no torque of it is sent: every arm is held by damped gravity compensation (the servos
holding the joints where they are) until the next control step, and the failure is kept in
`fault` for the match to void the rally.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from control.arm.computed_torque import ComputedTorque
from control.arm.joint_plan import JointPlan
from control.arm.osc import OperationalSpaceController
from control.arm.osc_config import OscConfig
from control.arm.tracker import PaddleTracker
from control.kinematics import ArenaKinematics
from sim import NUM_ROBOTS, Physics
from sim.config import check_count, check_range

_HOLD_DAMPING = 5.0
"""Joint damping of the hold after a controller failure [N m s/rad]."""


@dataclass(frozen=True, kw_only=True)
class ControlRate:
    """How often the control law runs."""

    period: int = 10
    """Physics steps between two computations of the law (10: 100 Hz on the 1 ms step)."""
    servo: bool = True
    """Joint servos inside MuJoCo hold the arms to their plans between two computations of the
    law (else its torques are held as they are)."""
    osc_window: tuple[float, float] | None = (0.25, 0.05)
    """Operational-space control of an arm from this long before its strike contact to this long
    after it [s], joint-space computed torque otherwise; ``None``: operational-space control of
    every arm at every control step (always so without `servo`, whose feedback computed torque
    needs)."""

    def __post_init__(self) -> None:
        check_count("period", self.period, 1, 50)
        if self.osc_window is not None:
            if len(self.osc_window) != 2:
                raise ValueError(
                    f"`osc_window` must be (before, after) in seconds or None, got {self.osc_window!r}"
                )
            for name, value in zip(("before", "after"), self.osc_window):
                check_range(f"osc_window {name}", value, 0.0, 10.0)


class ArmDriver:
    """Joint torques of all four arms from their joint plans, one batched step per control step."""

    def __init__(
        self, physics: Physics, osc: OscConfig | None = None, rate: ControlRate | None = None
    ) -> None:
        self.physics = physics
        self.rate = rate or ControlRate()
        """How often the law runs."""
        self.kin = ArenaKinematics(physics.model, physics.cfg)
        """Pinocchio model of the four arms (shared with the planner, which runs between ticks)."""
        self.osc = OperationalSpaceController(self.kin, osc)
        """The law of all four arms (at every control step, without a window)."""
        self.arm_oscs = [OperationalSpaceController(self.kin, osc, r) for r in range(NUM_ROBOTS)]
        """The law of each arm alone (around its strike contact)."""
        self.targets = self.osc.build_targets()
        """Paddle targets of the last control step."""
        self.tracker = PaddleTracker(self.kin)
        self.joint = ComputedTorque(physics)
        """The joint-space law of the moves between strikes."""
        window = self.rate.osc_window if self.rate.servo else None
        self._window = window or (0.0, 0.0)
        self._always_osc = window is None
        self.plans: Sequence[JointPlan] = ()
        """The plans the arms follow (set by the match after every decision)."""
        self.fault: str | None = None
        """The first controller failure since `take_fault` was last called."""
        self._limits = np.asarray(physics.cfg.torque_limits, dtype=float)
        self._servo_refs = np.zeros((4, NUM_ROBOTS, 7))
        self._hold_seconds = self.rate.period * physics.model.opt.timestep
        physics.servos.engage(self.rate.servo)

    def compute_torques(self) -> np.ndarray:
        """Joint torques for the current state and plans, shape (4, 7) [N m] (reused buffer).

        Never raises: a controller failure holds the arms (see the module docstring).
        """
        physics = self.physics
        t = physics.data.time
        try:
            tracker, plans = self.tracker, self.plans
            if self._always_osc:
                tracker.update_targets(plans, t, self.targets)
                tau = self.osc.update_from_physics(physics, self.targets)
                if self.rate.servo:  # The servos correct the arm's drift until the next step.
                    refs = self._update_servo_refs()
                    np.subtract(tau, physics.servos.compute_torques(refs, self.osc.state), out=tau)
                return tau
            tracker.update_reference(plans, t)
            tau = self.joint.update(tracker.reference[2])
            refs = self._update_servo_refs()  # The servos are the feedback on the plans.
            for robot in self.compute_striking(t):
                osc = self.arm_oscs[robot]
                tracker.update_targets(plans, t, self.targets, (robot,))
                tau[robot] = osc.update_from_physics(physics, self.targets)[0]
                # Its servo corrects the arm's drift from the law's torque until the next step.
                tau[robot] -= physics.servos.compute_torques(refs, osc.state)[robot]
            return tau
        except Exception as exc:  # The match voids the rally; the arms are held meanwhile.
            if self.fault is None:
                self.fault = f"{type(exc).__name__}: {exc}"
            return self.compute_hold_torques()

    def compute_striking(self, t: float) -> list[int]:
        """The arms under operational-space control at `t` [s]: all four without a window,
        else those whose strike contact is within `ControlRate.osc_window` of `t`."""
        if self._always_osc:
            return list(range(NUM_ROBOTS))
        before, after = self._window
        return [
            plan.robot
            for plan in self.plans
            if plan.t_hit is not None and plan.t_hit - before <= t <= plan.t_hit + after
        ]

    def _update_servo_refs(self) -> np.ndarray:
        """The servos' references from the tracker's plan reference, ramping until the next
        control step; the references (4, 4, 7) (a reused buffer)."""
        ref, refs = self.tracker.reference, self._servo_refs
        refs[:2], refs[3] = ref[:2], ref[2]
        np.multiply(ref[2], 0.5 * self._hold_seconds, out=refs[2])
        refs[2] += ref[1]
        self.physics.servos.set_references(refs)
        return refs

    def compute_hold_torques(self) -> np.ndarray:
        """Damped gravity compensation of every arm from MuJoCo's bias forces, shape (4, 7)
        [N m]; zero for any joint whose state is not finite."""
        d, dof = self.physics.data, self.physics.dof_idx
        tau = d.qfrc_bias[dof] - _HOLD_DAMPING * d.qvel[dof]
        tau[~np.isfinite(tau)] = 0.0
        tau = np.clip(tau, -self._limits, self._limits)
        if self.rate.servo:  # Hold the joints where they are, from the torque above on.
            refs, physics = self._servo_refs, self.physics
            refs[...] = 0.0
            refs[0] = np.nan_to_num(d.qpos[physics.qpos_idx])
            state = np.stack([refs[0], np.nan_to_num(d.qvel[dof])])
            tau -= physics.servos.compute_torques(refs, state)
            physics.servos.set_references(refs)
        return tau

    def take_fault(self) -> str | None:
        """The controller failure since the last call (then forgotten), or ``None``."""
        fault, self.fault = self.fault, None
        return fault

    def update_plans(self, plans: Sequence[JointPlan]) -> None:
        """Follow `plans` from the next control step on."""
        self.plans = plans

    def reset(self, plans: Sequence[JointPlan]) -> None:
        """Follow `plans`, replaced wholesale (after a restore): no cached hold is reused."""
        self.plans = plans
        self.tracker.reset()
