"""Joint-space computed torque of all four arms, from MuJoCo's own dynamics at the current state.

For each arm following a joint plan with reference accelerations ``ddq_d``::

    tau = M(q) ddq_d + h(q, dq) - f_passive(q, dq)

with the joint-space inertia ``M``, the bias torques ``h`` (gravity, Coriolis, centrifugal:
``qfrc_bias``) and the passive joint forces (damping: ``qfrc_passive``) that MuJoCo computed in
``mj_step1`` for the state being stepped, so the feedforward is the simulation's exact inverse
dynamics at zero tracking error. The feedback on the plan
(``q_d - q``, ``dq_d - dq``) comes from the joint servos inside MuJoCo (`sim.servos`), at every
physics step. The result is clipped to the Panda's torque limits; a NaN or an infinity is never
saturated into a limit torque (`NonFiniteControl`, as the operational-space law).

The arm driver (`control.driver`) uses it for the moves between strikes; a strike's last part is
tracked in operational space (`control.arm.osc`).
"""

from __future__ import annotations

import mujoco
import numpy as np

from control.arm.osc import NonFiniteControl, compute_nonfinite_message
from control.linalg import clip
from sim import NUM_ROBOTS, Physics
from sim.physics import is_all_finite
from sim.servos import block_view


class ComputedTorque:
    """``M(q) ddq_d + h(q, dq) - f_passive`` for all four arms at once, from the physics' current MjData.

    Valid between ``mj_step1`` and ``mj_step2`` (or after ``mj_forward``), where MuJoCo's mass
    matrix and bias forces belong to the state being stepped.
    """

    def __init__(self, physics: Physics) -> None:
        self._physics = physics
        nv = physics.model.nv
        self._dof = physics.dof_idx
        self._acc = np.zeros(nv)  # ddq_d scattered into the full velocity space (others 0).
        self._force = np.zeros(nv)
        self._tau = np.zeros((NUM_ROBOTS, physics.dof_idx.shape[1]))
        self._tau_flat = self._tau.reshape(-1)
        limits = np.asarray(physics.cfg.torque_limits, dtype=float)
        self._tau_max = np.broadcast_to(limits, self._tau.shape).copy()
        self._tau_min = -self._tau_max
        # Views of the arms' entries when their dofs are one run (no gathers on the hot path).
        d = physics.data
        views = [block_view(a, self._dof) for a in (self._acc, self._force, d.qfrc_bias,
                                                    d.qfrc_passive)]  # fmt: skip
        self._views: list[np.ndarray] | None = None
        if all(v is not None for v in views):
            self._views = [v for v in views if v is not None]

    def update(self, ddq: np.ndarray) -> np.ndarray:
        """Torques (4, 7) [N m] giving the arms joint accelerations `ddq` (4, 7) [rad/s^2] at the
        current state (the returned array is reused by the next call).

        Raises:
            NonFiniteControl: a NaN or an infinity in `ddq`, the state or the torques; the
                reused output array then holds NaN.
        """
        physics = self._physics
        m, d, dof, tau, views = physics.model, physics.data, self._dof, self._tau, self._views
        if views is None:
            self._acc[dof] = ddq
            mujoco.mj_mulM(m, d, self._force, self._acc)
            np.add(self._force[dof], d.qfrc_bias[dof], out=tau)
            tau -= d.qfrc_passive[dof]
        else:
            acc, force, bias, passive = views
            acc[...] = ddq
            mujoco.mj_mulM(m, d, self._force, self._acc)
            np.add(force, bias, out=tau)
            tau -= passive
        # Checked before the clip, which would turn an infinity into a limit torque.
        if not is_all_finite(self._tau_flat):
            quantities = {
                "ddq": np.asarray(ddq),
                "q": d.qpos[physics.qpos_idx],
                "dq": d.qvel[dof],
                "bias": d.qfrc_bias[dof],
                "passive": d.qfrc_passive[dof],
                "torque": tau,
            }
            tau.fill(np.nan)  # A stale reference to the reused buffer is no torque either.
            raise NonFiniteControl(compute_nonfinite_message("computed torque", quantities))
        clip(tau, self._tau_min, self._tau_max, out=tau)
        return tau
