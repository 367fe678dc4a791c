"""Pinocchio models of the four arms, matched to the compiled MuJoCo arena.

The only module importing Pinocchio; its ``xyzw`` quaternions and camelCase API stop here (every
quaternion crossing this module's boundary is ``wxyz``).

Each arm is the Panda of the `example-robot-data` URDF with its fingers locked
(``buildReducedModel``, 7 DoF). Its base transform, its link inertias (link7 merged with the
paddle), its armature and the paddle frame are read from the MjModel, so Pinocchio's kinematics
and dynamics equal MuJoCo's. Two kinds of model are built:

- one 7-DoF model per arm (`ArenaKinematics.arm_models`), a branch of the universe at its base;
- two Pinocchio data per arm: one for planning and tests (the one-arm methods), one for the
  control hot path (`ArenaKinematics.update_dynamics`, `update_kinematics`), so that planning
  spread over ticks never finds its results overwritten by a control step.

The hot path fills (4, ...) buffers arm by arm: a few Pinocchio calls on the 7-DoF model cost
about a fifth of the same calls on one 28-DoF model of all four arms, with the same numbers (the
branches of such a model never mix).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence

import mujoco
import numpy as np
import pinocchio as pin

from sim import NUM_ROBOTS, ArenaConfig, paddle_site_name
from sim.config import check_vector
from sim.constants import ARM_JOINTS, check_robot, robot_prefix
from sim.panda import find_panda_urdf

NQ = 7
"""Joints per arm."""
_FINGERS = ("panda_finger_joint1", "panda_finger_joint2")
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _mj_pose(pos: np.ndarray, wxyz: np.ndarray) -> pin.SE3:
    return pin.SE3(
        pin.Quaternion(float(wxyz[0]), *map(float, wxyz[1:])).matrix(), np.array(pos, dtype=float)
    )


def _mj_body_inertia(mj_model: mujoco.MjModel, body: int) -> pin.Inertia:
    """Inertia of MuJoCo body `body` about its own frame origin, expressed in its frame."""
    rot = _mj_pose(np.zeros(3), mj_model.body_iquat[body]).rotation
    inertia = rot @ np.diag(mj_model.body_inertia[body]) @ rot.T
    return pin.Inertia(float(mj_model.body_mass[body]), mj_model.body_ipos[body].copy(), inertia)


def build_reduced_panda() -> pin.Model:
    """The URDF Panda with both fingers locked at their neutral position (nq = nv = 7)."""
    full = pin.buildModelFromUrdf(str(find_panda_urdf()))
    locked = [full.getJointId(name) for name in _FINGERS]
    return pin.buildReducedModel(full, locked, pin.neutral(full))


def _add_arm(
    model: pin.Model, panda: pin.Model, mj_model: mujoco.MjModel, robot: int, armature: float
) -> int:
    """Append `robot`'s arm to `model` as a branch of the universe; return its paddle frame id."""
    prefix = robot_prefix(robot)
    link0 = mj_model.body(f"{prefix}panda_link0")
    if link0.parentid[0] != 0:
        raise ValueError(f"{prefix}panda_link0 must be a child of the world body")
    base = _mj_pose(link0.pos, link0.quat)
    parent = 0
    for k, name in enumerate(ARM_JOINTS, start=1):
        pj = panda.getJointId(name)
        placement = panda.jointPlacements[pj]
        if k == 1:
            placement = base * placement
        idx = panda.joints[pj].idx_v
        parent = model.addJoint(
            parent,
            panda.joints[pj],
            placement,
            f"{prefix}{name}",
            panda.effortLimit[idx : idx + 1],
            panda.velocityLimit[idx : idx + 1],
            panda.lowerPositionLimit[idx : idx + 1],
            panda.upperPositionLimit[idx : idx + 1],
        )
        body = mj_model.body(f"{prefix}panda_link{k}").id
        inertia = _mj_body_inertia(mj_model, body)
        if k == NQ:
            # Bodies welded to link7 (the paddle) move with it: merge their inertias.
            for child in range(mj_model.nbody):
                if mj_model.body_parentid[child] == body and mj_model.body_jntnum[child] == 0:
                    pose = _mj_pose(mj_model.body_pos[child], mj_model.body_quat[child])
                    inertia = inertia + pose.act(_mj_body_inertia(mj_model, child))
        model.appendBodyToJoint(parent, inertia, pin.SE3.Identity())
        model.addFrame(
            pin.Frame(f"{prefix}panda_link{k}", parent, pin.SE3.Identity(), pin.FrameType.BODY)
        )
    site = mj_model.site(paddle_site_name(robot))
    site_body = int(site.bodyid[0])
    placement = _mj_pose(site.pos, site.quat)
    # Walk up to link7 composing the fixed placements (the site sits on the paddle body).
    link7 = mj_model.body(f"{prefix}panda_link{NQ}").id
    while site_body != link7:
        if mj_model.body_jntnum[site_body] != 0:
            raise ValueError(f"{paddle_site_name(robot)} is not rigidly attached to link7")
        placement = (
            _mj_pose(mj_model.body_pos[site_body], mj_model.body_quat[site_body]) * placement
        )
        site_body = int(mj_model.body_parentid[site_body])
    start = model.nv - NQ
    model.armature[start:] = armature
    return model.addFrame(
        pin.Frame(paddle_site_name(robot), parent, placement, pin.FrameType.OP_FRAME)
    )


class ArenaKinematics:
    """Kinematics and dynamics of the four arms, in the world frame of the arena.

    Attributes:
        arm_models: One 7-DoF Pinocchio model per arm (its base transform folded into joint 1).
        model: The 28-DoF model of all four arms; arm ``i`` has joints ``7i .. 7i+6``.
        lower, upper: Joint position limits, shape (7,) [rad].
        ready_q: The arena's ready pose, shape (7,) [rad].
        speed_limits: Joint speed limits, shape (7,) [rad/s].
        torque_limits: Joint torque limits, shape (7,) [N m].
        damping: Viscous joint damping of the MuJoCo model, shape (7,) [N m s/rad].
    """

    def __init__(self, mj_model: mujoco.MjModel, cfg: ArenaConfig | None = None) -> None:
        cfg = cfg or ArenaConfig()
        panda = build_reduced_panda()
        self.arm_models: list[pin.Model] = []
        self._arm_frames: list[int] = []
        for robot in range(NUM_ROBOTS):
            model = pin.Model()
            self._arm_frames.append(_add_arm(model, panda, mj_model, robot, cfg.armature))
            self.arm_models.append(model)
        self._arm_datas = [m.createData() for m in self.arm_models]
        self._control_datas = [m.createData() for m in self.arm_models]  # The hot path's.
        self.lower = self.arm_models[0].lowerPositionLimit.copy()
        self.upper = self.arm_models[0].upperPositionLimit.copy()
        self.speed_limits = self.arm_models[0].velocityLimit.copy()
        self.torque_limits = np.asarray(cfg.torque_limits, dtype=float)
        dofs = [mj_model.joint(f"{robot_prefix(0)}{j}").dofadr[0] for j in ARM_JOINTS]
        self.damping = mj_model.dof_damping[dofs].copy()
        self.gravity = float(cfg.gravity)
        """Gravity's magnitude [m/s^2]."""
        self.gravity_on = True
        """Whether the models have gravity (`update_gravity`)."""
        self.shoulders = np.zeros((NUM_ROBOTS, 3))
        """World position of each arm's shoulder (joint 2 axis), shape (4, 3) [m]."""
        for robot, (model, data) in enumerate(zip(self.arm_models, self._arm_datas)):
            pin.forwardKinematics(model, data, pin.neutral(model))
            self.shoulders[robot] = data.oMi[2].translation
        self.reach = self._sample_reach()
        """Largest distance from shoulder to paddle centre over random joint vectors [m]."""
        # Hot-path buffers (see `update_dynamics`).
        n = NUM_ROBOTS
        self._all_arms = tuple(range(n))
        self._zero_acc = np.zeros(NQ)
        self.minv = np.zeros((n, NQ, NQ))
        """Inverse joint-space inertia of each arm (armature included), shape (4, 7, 7) [1/(kg m^2)]."""
        self.bias = np.zeros((n, NQ))
        """Gravity + Coriolis + centrifugal torques of each arm, shape (4, 7) [N m]."""
        self.jacobian = np.zeros((n, 6, NQ))
        """Paddle Jacobian (rows: linear; angular, along world axes), shape (4, 6, 7)."""
        self.paddle_pose = np.zeros((n, 4, 4))
        """Paddle face pose in the world as homogeneous matrices ``[[R, p], [0, 1]]``, shape (4, 4, 4)."""
        self.paddle_pos = self.paddle_pose[:, :3, 3]
        """Paddle face centre in the world, shape (4, 3) [m] (a view of `paddle_pose`)."""
        self.paddle_rot = self.paddle_pose[:, :3, :3]
        """Paddle face orientation (columns: its axes), shape (4, 3, 3) (a view of `paddle_pose`)."""
        self.bias_acc = np.zeros((n, 6))
        """Paddle acceleration at zero joint acceleration, ``Jdot qdot``, shape (4, 6) [m/s^2, rad/s^2]."""
        self.ready_q = np.asarray(cfg.ready_q, dtype=float)

    def _sample_reach(self, samples: int = 3000) -> float:
        model, data, frame = self.arm_models[0], self._arm_datas[0], self._arm_frames[0]
        rng = np.random.default_rng(0)
        best = 0.0
        for q in rng.uniform(self.lower, self.upper, size=(samples, NQ)):
            pin.forwardKinematics(model, data, q)
            pos = pin.updateFramePlacement(model, data, frame).translation
            best = max(best, float(np.linalg.norm(pos - self.shoulders[0])))
        return best

    # --- validation --------------------------------------------------------------------------
    @staticmethod
    def _check_q(q, name: str = "q") -> np.ndarray:
        # What planning passes, a finite float64 array of shape (7,), is returned as is at once.
        fast = type(q) is np.ndarray and q.dtype == np.float64 and q.shape == (NQ,)
        return q if fast and math.isfinite(q.dot(q)) else check_vector(name, q, NQ)

    # --- one arm (planning, tests) -----------------------------------------------------------
    def update_gravity(self, on: bool) -> None:
        """Switch gravity on or off in every Pinocchio model (follow `Physics.set_gravity`)."""
        self.gravity_on = bool(on)
        g = np.array([0.0, 0.0, -self.gravity if on else 0.0, 0.0, 0.0, 0.0])
        for model in self.arm_models:
            model.gravity = pin.Motion(g)

    def compute_paddle_pose(self, robot: int, q) -> tuple[np.ndarray, np.ndarray]:
        """Paddle face centre [m] and orientation (wxyz) in the world for joint positions `q` [rad]."""
        pose = self._paddle_se3(robot, q)
        x, y, z, w = pin.Quaternion(pose.rotation).coeffs()
        return pose.translation.copy(), np.array([w, x, y, z])

    def compute_paddle_transform(self, robot: int, q) -> tuple[np.ndarray, np.ndarray]:
        """Paddle face centre [m] and rotation matrix (3, 3) in the world for `q` [rad]."""
        pose = self._paddle_se3(robot, q)
        return pose.translation.copy(), pose.rotation.copy()

    def _paddle_se3(self, robot: int, q) -> pin.SE3:
        check_robot(robot)
        q = self._check_q(q)
        model, data = self.arm_models[robot], self._arm_datas[robot]
        pin.forwardKinematics(model, data, q)
        return pin.updateFramePlacement(model, data, self._arm_frames[robot])

    def compute_paddle_frame(self, robot: int, q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """`compute_paddle_transform` and `compute_paddle_jacobian` from one kinematics pass:
        face centre [m], rotation (3, 3) and Jacobian (6, 7), views valid until the next call
        for `robot` (`q` must be a finite float array of shape (7,))."""
        model, data, frame = self.arm_models[robot], self._arm_datas[robot], self._arm_frames[robot]
        jac = pin.computeFrameJacobian(model, data, q, frame, _LWA)
        pose = data.oMf[frame]  # Set by the same pass, as `updateFramePlacement` would.
        return pose.translation, pose.rotation, jac

    def compute_paddle_jacobian(self, robot: int, q) -> np.ndarray:
        """Paddle Jacobian (6, 7): rows 0-2 linear velocity of the face centre, 3-5 angular
        velocity, both along world axes [m/rad, 1]."""
        check_robot(robot)
        q = self._check_q(q)
        model, data = self.arm_models[robot], self._arm_datas[robot]
        return pin.computeFrameJacobian(model, data, q, self._arm_frames[robot], _LWA).copy()

    def compute_mass_matrix(self, robot: int, q) -> np.ndarray:
        """Joint-space inertia (7, 7) of `robot`'s arm at `q`, armature included [kg m^2]."""
        check_robot(robot)
        q = self._check_q(q)
        model, data = self.arm_models[robot], self._arm_datas[robot]
        mass = pin.crba(model, data, q).copy()
        return np.triu(mass) + np.triu(mass, 1).T

    def compute_bias(self, robot: int, q, dq) -> np.ndarray:
        """Gravity + Coriolis + centrifugal torques (7,) of `robot`'s arm at (`q`, `dq`) [N m]."""
        check_robot(robot)
        q, dq = self._check_q(q), self._check_q(dq, "dq")
        model, data = self.arm_models[robot], self._arm_datas[robot]
        return pin.nonLinearEffects(model, data, q, dq).copy()

    def compute_inverse_dynamics(self, robot: int, q, dq, ddq) -> np.ndarray:
        """Torques (7,) that produce joint accelerations `ddq` [rad/s^2] at (`q`, `dq`) [N m]."""
        check_robot(robot)
        q, dq, ddq = self._check_q(q), self._check_q(dq, "dq"), self._check_q(ddq, "ddq")
        model, data = self.arm_models[robot], self._arm_datas[robot]
        return pin.rnea(model, data, q, dq, ddq).copy()

    def compute_inverse_dynamics_rows(
        self, robot: int, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray
    ) -> Iterator[np.ndarray]:
        """`compute_inverse_dynamics` of each row of the (n, 7) float arrays `q`, `dq`, `ddq`
        in turn, without the checks (planning passes sampled plans: finite by construction);
        each torque (7,) [N m] is valid until the next one is made."""
        model, data, rnea = self.arm_models[check_robot(robot)], self._arm_datas[robot], pin.rnea
        for k in range(len(q)):
            yield rnea(model, data, q[k], dq[k], ddq[k])

    def compute_paddle_bias_acc(self, robot: int, q, dq) -> np.ndarray:
        """``Jdot qdot`` (6,) of the paddle: its acceleration at zero joint acceleration."""
        check_robot(robot)
        q, dq = self._check_q(q), self._check_q(dq, "dq")
        model, data = self.arm_models[robot], self._arm_datas[robot]
        pin.forwardKinematics(model, data, q, dq, np.zeros(NQ))
        acc = pin.getFrameClassicalAcceleration(model, data, self._arm_frames[robot], _LWA)
        return acc.vector.copy()

    # --- all arms, the control hot path ------------------------------------------------------
    def update_kinematics(self, q: np.ndarray, dq: np.ndarray, arms: Sequence[int] = ()) -> None:
        """Fill `jacobian`, `paddle_pose` and `bias_acc` of the arms `arms` (empty: all four; the
        others' entries are left as they were; never `minv`, `bias`). Layout of `update_dynamics`.
        """
        q, dq = q.reshape(NUM_ROBOTS, NQ), dq.reshape(NUM_ROBOTS, NQ)
        forward, jacobians, zero = pin.forwardKinematics, pin.computeJointJacobians, self._zero_acc
        models, datas = self.arm_models, self._control_datas
        for i in arms or self._all_arms:
            model, data = models[i], datas[i]
            forward(model, data, q[i], dq[i], zero)
            jacobians(model, data)  # From the placements just computed.
            self._update_frame(i, model, data)

    def update_dynamics(self, q: np.ndarray, dq: np.ndarray, arms: Sequence[int] = ()) -> None:
        """Fill `minv`, `bias`, `jacobian`, `paddle_pose` and `bias_acc` of the arms `arms`
        (empty: all four; the others' entries are left as they were).

        Three Pinocchio passes per arm plus three cheap calls; no checks.

        Args:
            q: Joint positions, C-contiguous float64 of shape (4, 7) or (28,) [rad].
            dq: Joint velocities, same layout [rad/s].
            arms: The arms to update.
        """
        q, dq = q.reshape(NUM_ROBOTS, NQ), dq.reshape(NUM_ROBOTS, NQ)
        minv, bias, zero = self.minv, self.bias, self._zero_acc
        models, datas = self.arm_models, self._control_datas
        for i in arms or self._all_arms:
            model, data, qi, dqi = models[i], datas[i], q[i], dq[i]
            # computeMinverse fills the whole matrix, and leaves the world Jacobians data.J at q.
            minv[i] = pin.computeMinverse(model, data, qi)
            # The bias torques; then data.a = the joints' bias accelerations (zero joint
            # acceleration) for the paddle's Jdot qdot (RNEA does not leave data.a set).
            bias[i] = pin.nonLinearEffects(model, data, qi, dqi)
            pin.forwardKinematics(model, data, qi, dqi, zero)
            self._update_frame(i, model, data)

    def _update_frame(self, i: int, model: pin.Model, data: pin.Data) -> None:
        frame = self._arm_frames[i]
        self.jacobian[i] = pin.getFrameJacobian(model, data, frame, _LWA)
        # oMf[frame] as the Jacobian set it; faster than reading oMf.
        self.paddle_pose[i] = pin.updateFramePlacement(model, data, frame).homogeneous
        self.bias_acc[i] = pin.getFrameClassicalAcceleration(model, data, frame, _LWA).vector
