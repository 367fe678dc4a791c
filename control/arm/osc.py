"""Operational-space control of the four paddles, all arms in one batched step.

For each arm, with paddle Jacobian ``J`` (6x7, world axes), joint-space inertia ``M`` and bias
torques ``h`` (gravity, Coriolis, centrifugal), both from Pinocchio at the measured state::

    a*    = a_d + Kp e + Kd (v_d - J dq) - Jdot dq         desired task acceleration
    Lambda = (J M^-1 J^T + diag(rho))^-1                   task inertia, damped near singularities
    tau0  = Kp_n (q_n - q) - Kd_n dq                       posture, acts in the null space
    tau   = J^T Lambda (a* - J M^-1 tau0) + tau0 + h + tau_guard

``J^T Lambda (a* - J M^-1 tau0) + tau0`` equals ``J^T Lambda a* + N^T tau0`` with the dynamically
consistent projector ``N^T = I - J^T Lambda J M^-1``, with one small solve instead of a 7x7 product.
``e`` is the position error and ``sin(angle) * axis`` of the rotation from the current to the
desired face frame, both clipped (far targets saturate instead of blowing up). ``tau_guard``
pushes joints back from their limits and brakes joints faster than their speed limit. The result
is clipped to the Panda's torque limits.

Non-finite values are never saturated into torques: the clips propagate NaN (numpy's clip, like
``np.minimum`` and ``np.maximum``, unlike ``np.fmin``/``np.fmax``), so a NaN or an infinity in the
state, the targets or Pinocchio's terms reaches the unclipped torque, which is checked before the
final clip; then `NonFiniteControl` is raised (naming the arms and the quantities) and no torque
is returned.

The hot path is a handful of Pinocchio calls per arm and ~30 numpy operations on (n, ., .)
stacks with preallocated outputs; an instance drives all four arms (n = 4) or one (n = 1: the
arm driver runs the law only for the arm whose strike is near).
"""

from __future__ import annotations

import numpy as np

from control.arm.osc_config import OscConfig
from control.arm.paddle_targets import PaddleTargets
from control.kinematics import NQ, ArenaKinematics
from control.linalg import clip, solve_linear
from sim import NUM_ROBOTS, Physics
from sim.constants import check_robot
from sim.physics import is_all_finite


class NonFiniteControl(ValueError):
    """A controller met a NaN or an infinity (state, targets or result): no torques returned."""


def compute_nonfinite_message(
    controller: str, quantities: dict[str, np.ndarray], first: int = 0
) -> str:
    """Which arms hold non-finite values in which of `quantities` (arms along axis 0 of each,
    the first of them arm `first`)."""
    bad = []
    for name, values in quantities.items():
        values = np.asarray(values)
        arms = np.flatnonzero(~np.isfinite(values.reshape(values.shape[0], -1)).all(axis=1))
        arms += first
        if arms.size:
            plural = "s" if arms.size > 1 else ""
            bad.append(f"{name} of arm{plural} {', '.join(map(str, arms))}")
    return f"{controller}: non-finite {'; '.join(bad) or 'values'}; no torques returned"


class OperationalSpaceController:
    """Paddle pose/velocity/acceleration tracking for all four arms at once, or for one.

    One instance owns every buffer (the Pinocchio terms are `kin`'s); `update` returns an (n, 7)
    torque array that is overwritten by the next call: n = 4 for all arms, n = 1 for `robot`.
    """

    def __init__(
        self, kin: ArenaKinematics, cfg: OscConfig | None = None, robot: int | None = None
    ) -> None:
        self.kin = kin
        self.cfg = cfg = cfg or OscConfig()
        self.robot = robot
        """The one arm driven, or ``None`` for all four."""
        rows = slice(None) if robot is None else slice(check_robot(robot), robot + 1)
        self._rows = rows  # This instance's arms in the (4, ...) arrays of `kin` and the targets.
        self._arms = () if robot is None else (robot,)  # The arms `kin` updates (() = all).
        n = NUM_ROBOTS if robot is None else 1
        self._emax_raw = np.array([cfg.max_pos_error] * 3 + [cfg.max_rot_error] * 3)
        self._reg = np.diag([cfg.singular_damping_pos] * 3 + [cfg.singular_damping_rot] * 3)
        self._tau_max = kin.torque_limits
        self._q_lo = kin.lower + cfg.limit_margin
        self._q_hi = kin.upper - cfg.limit_margin
        self._v_max = kin.speed_limits * cfg.speed_fraction
        kin.update_gravity(True)
        # Pose error: E = [Rd | pd | -I] @ B with B = [[R^T, 0], [0, 1], [0, p]] copied from the
        # paddle's homogeneous matrix, so E = [Rd R^T | pd - p]; then err = vec(E) @ W with the
        # stiffness folded into W (the vee of Rd R^T gives sin(angle) * axis).
        self._b = np.zeros((n, 7, 4))
        self._b[:, 3, 3] = 1.0
        self._b_rot, self._b_pos = self._b[:, :3, :3], self._b[:, 4:, 3]  # R^T and p go here
        # Views of `kin`'s terms (updated in place by `kin`: these views stay current).
        self._jac, self._minv = kin.jacobian[rows], kin.minv[rows]
        self._bias, self._bias_acc = kin.bias[rows], kin.bias_acc[rows]
        pose = kin.paddle_pose[rows]
        self._pose_rot_t, self._pose_pos = pose[:, :3, :3].transpose(0, 2, 1), pose[:, :3, 3]
        w = np.zeros((12, 6))
        w[[3, 7, 11], [0, 1, 2]] = cfg.kp_pos
        half = 0.5 * cfg.kp_rot
        for row, (plus, minus) in enumerate(((9, 6), (2, 8), (4, 1)), start=3):
            w[plus, row], w[minus, row] = half, -half
        self._w = w
        full6, full7 = (n, 6), (n, NQ)  # constants pre-broadcast: ufuncs skip broadcasting
        self._emax = np.broadcast_to(cfg.kp * self._emax_raw, full6).copy()
        self._emin = -self._emax
        self._kd = np.broadcast_to(cfg.kd, full6).copy()
        self._reg = np.broadcast_to(self._reg, (n, 6, 6)).copy()
        # Joint-space terms act on the state s = (q, dq), shape (2, 4, 7).
        self._s_ref = np.zeros((2, n, NQ))  # (posture, 0): `update` copies the posture in
        self._s_gain = np.stack([np.full(full7, cfg.kp_posture), np.full(full7, cfg.kd_posture)])
        self._s_lo = np.stack(
            [np.broadcast_to(self._q_lo, full7), np.broadcast_to(-self._v_max, full7)]
        )
        self._s_hi = np.stack(
            [np.broadcast_to(self._q_hi, full7), np.broadcast_to(self._v_max, full7)]
        )
        self._s_guard_gain = np.stack(
            [np.full(full7, cfg.limit_stiffness), np.full(full7, cfg.speed_damping)]
        )
        self._tau_max = np.broadcast_to(self._tau_max, full7).copy()
        self._tau_min = -self._tau_max
        # Work buffers, and views of them made once. The state is every arm's (as read).
        self._all_state = np.zeros((2, NUM_ROBOTS, NQ))
        self._all_q, self._all_dq = self._all_state[0], self._all_state[1]
        self._state = self._all_state[:, rows]
        self._q, self._dq = self._state[0], self._state[1]
        self._dq_col = self._dq[:, :, None]
        self._e = np.zeros((n, 3, 4))
        self._e_flat = self._e.reshape(n, 12)
        self._xt = np.zeros((n, 6, NQ))  # J M^-1
        self._linv = np.zeros((n, 6, 6))  # J M^-1 J^T + reg
        self._err = np.zeros((n, 6))
        self._xdot = np.zeros((n, 6, 1))
        self._xdot_flat = self._xdot.reshape(n, 6)
        self._acc = np.zeros((n, 6))
        self._tmp6 = np.zeros((n, 6))
        self._col6 = np.zeros((n, 6, 1))
        self._col6_flat = self._col6.reshape(n, 6)
        self._force = np.zeros((n, 6))
        self._force_row = self._force[:, None, :]
        self._row7 = np.zeros((n, 1, NQ))
        self._row7_flat = self._row7.reshape(n, NQ)
        self._s_tmp = np.zeros((2, n, NQ))
        self._s_tmp_q, self._s_tmp_dq, self._s_ref_q = (
            self._s_tmp[0],
            self._s_tmp[1],
            self._s_ref[0],
        )
        self._tau0 = np.zeros((n, NQ))
        self._tau0_col = self._tau0[:, :, None]
        self._tau = np.zeros((n, NQ))
        self._tau_flat = self._tau.reshape(-1)

    # --- setup -------------------------------------------------------------------------------
    def build_targets(self, q: np.ndarray | None = None) -> PaddleTargets:
        """Targets holding each arm still at its paddle pose for joints `q` (4, 7) (default: the
        arena's ready pose), with that pose as the null-space posture."""
        kin = self.kin
        targets = PaddleTargets(shoulders=kin.shoulders, reach=kin.reach)
        q = np.tile(kin.ready_q, (NUM_ROBOTS, 1)) if q is None else np.asarray(q, dtype=float)
        for robot in range(NUM_ROBOTS):
            pos, rot = kin.compute_paddle_transform(robot, q[robot])
            targets.set(robot, pos=pos, rot=rot)
            targets.set_posture(robot, q[robot])
        return targets

    @property
    def state(self) -> np.ndarray:
        """The arms' joint positions [rad] and speeds [rad/s] of the last update, (2, 4, 7) (a
        view, overwritten by the next update; every arm's, whichever this instance drives)."""
        return self._all_state

    @property
    def gravity_on(self) -> bool:
        """Whether the controller compensates gravity (its kinematics' models have it)."""
        return self.kin.gravity_on

    def update_gravity(self, on: bool) -> None:
        """Compensate gravity or not (follow `Physics.set_gravity`), in the shared kinematics."""
        if bool(on) != self.kin.gravity_on:
            self.kin.update_gravity(on)

    # --- control -----------------------------------------------------------------------------
    def update_from_physics(self, physics: Physics, targets: PaddleTargets) -> np.ndarray:
        """`update` with the arms' state read from `physics` (gravity follows it too).

        Raises:
            NonFiniteControl: as `update`.
        """
        if physics.gravity_on != self.kin.gravity_on:
            self.kin.update_gravity(physics.gravity_on)
        physics.copy_arm_state(self._all_q, self._all_dq)
        return self._update(targets)

    def update(self, q: np.ndarray, dq: np.ndarray, targets: PaddleTargets) -> np.ndarray:
        """Torques (n, 7) [N m] for joint positions `q` (4, 7) [rad] and speeds `dq` [rad/s].

        `q` and `dq` must hold finite values (the physics' state; the targets are checked when
        set). The returned array is reused by the next call.

        Raises:
            NonFiniteControl: a NaN or an infinity in `q`, `dq`, the targets or the resulting
                torques (targets written directly bypass their own checks); the reused output
                array then holds NaN.
        """
        self._all_q[:] = q
        self._all_dq[:] = dq
        return self._update(targets)

    def _update(self, targets: PaddleTargets) -> np.ndarray:
        add, sub, mul, mm = np.add, np.subtract, np.multiply, np.matmul
        state, s_tmp, rows = self._state, self._s_tmp, self._rows
        self.kin.update_dynamics(self._all_q, self._all_dq, self._arms)
        jac, xt, linv = self._jac, self._xt, self._linv
        mm(jac, self._minv, xt)  # J M^-1 (= (M^-1 J^T)^T, M symmetric)
        mm(xt, jac.transpose(0, 2, 1), linv)
        add(linv, self._reg, linv)
        # Pose error, scaled by the stiffness and clipped (NaN-propagating clips throughout).
        err = self._err
        self._b_rot[...] = self._pose_rot_t
        self._b_pos[...] = self._pose_pos
        mm(targets.pose_rows[rows], self._b, self._e)
        mm(self._e_flat, self._w, err)
        clip(err, self._emin, self._emax, out=err)
        # Desired task acceleration a* = Kp e + Kd (v_d - J dq) + a_d - Jdot dq.
        acc, tmp6 = self._acc, self._tmp6
        mm(jac, self._dq_col, self._xdot)
        sub(targets.vel[rows], self._xdot_flat, tmp6)
        mul(tmp6, self._kd, tmp6)
        add(err, tmp6, acc)
        add(acc, targets.acc[rows], acc)
        sub(acc, self._bias_acc, acc)
        # Posture torque tau0 = Kp_n (q_n - q) - Kd_n dq, and its task effect J M^-1 tau0.
        tau0 = self._tau0
        self._s_ref_q[...] = targets.posture[rows]
        sub(self._s_ref, state, s_tmp)
        mul(s_tmp, self._s_gain, s_tmp)
        add(self._s_tmp_q, self._s_tmp_dq, tau0)
        mm(xt, self._tau0_col, self._col6)
        sub(acc, self._col6_flat, acc)
        solve_linear(linv, acc, out=self._force)
        mm(self._force_row, jac, self._row7)
        tau = self._tau
        add(self._row7_flat, tau0, tau)
        add(tau, self._bias, tau)
        # Joint-limit push-back and over-speed brake (not projected: they protect the arm).
        clip(state, self._s_lo, self._s_hi, out=s_tmp)
        sub(s_tmp, state, s_tmp)
        mul(s_tmp, self._s_guard_gain, s_tmp)
        add(tau, self._s_tmp_q, tau)
        add(tau, self._s_tmp_dq, tau)
        # Checked before the clip, which would turn an infinity into a limit torque.
        if not is_all_finite(self._tau_flat):
            message = compute_nonfinite_message(
                "operational-space control", self._quantities(targets), first=rows.start or 0
            )
            tau.fill(np.nan)  # A stale reference to the reused buffer is no torque either.
            raise NonFiniteControl(message)
        clip(tau, self._tau_min, self._tau_max, out=tau)
        return tau

    def _quantities(self, targets: PaddleTargets) -> dict[str, np.ndarray]:
        """The inputs, Pinocchio's terms and the unclipped torques by name (`NonFiniteControl`),
        this instance's arms only."""
        kin, rows = self.kin, self._rows
        return {
            "q": self._q, "dq": self._dq, "targets.pos": targets.pos[rows],
            "targets.rot": targets.rot[rows], "targets.pose_rows": targets.pose_rows[rows, :, 4:],
            "targets.vel": targets.vel[rows], "targets.acc": targets.acc[rows],
            "targets.posture": targets.posture[rows], "Minv": self._minv, "bias": self._bias,
            "jacobian": self._jac, "paddle_pose": kin.paddle_pose[rows],
            "bias_acc": self._bias_acc, "torque": self._tau,
        }  # fmt: skip
