"""Pinocchio's four arms against the compiled MuJoCo arena: poses, Jacobians, dynamics."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from control.kinematics import ArenaKinematics
from sim import Physics, paddle_site_name


@pytest.fixture(scope="module")
def physics() -> Physics:
    return Physics()


@pytest.fixture(scope="module")
def kin(physics: Physics) -> ArenaKinematics:
    return ArenaKinematics(physics.model, physics.cfg)


def _mj_state(physics: Physics, robot: int, q, dq) -> None:
    d = physics.data
    d.qpos[physics.qpos_idx[robot]] = q
    d.qvel[physics.dof_idx[robot]] = dq
    mujoco.mj_forward(physics.model, d)


def test_paddle_pose_matches_mujoco_when_joints_random(physics, kin):
    rng = np.random.default_rng(1)
    for robot in range(4):
        site = physics.model.site(paddle_site_name(robot)).id
        for _ in range(10):
            q = rng.uniform(kin.lower, kin.upper)
            _mj_state(physics, robot, q, np.zeros(7))
            pos, rot = kin.compute_paddle_transform(robot, q)
            mj_rot = physics.data.site_xmat[site].reshape(3, 3)
            assert np.linalg.norm(pos - physics.data.site_xpos[site]) < 1e-6
            angle = np.arccos(np.clip((np.trace(rot.T @ mj_rot) - 1) / 2, -1, 1))
            assert angle < 1e-6
            _, wxyz = kin.compute_paddle_pose(robot, q)
            quat = np.empty(4)
            mujoco.mju_mat2Quat(quat, mj_rot.reshape(-1))
            assert min(np.abs(wxyz - quat).max(), np.abs(wxyz + quat).max()) < 1e-6


def test_paddle_jacobian_matches_finite_differences_when_joints_random(kin):
    rng = np.random.default_rng(2)
    eps = 1e-6
    for robot in range(4):
        q = rng.uniform(kin.lower + 0.1, kin.upper - 0.1)
        jac = kin.compute_paddle_jacobian(robot, q)
        pos0, rot0 = kin.compute_paddle_transform(robot, q)
        for j in range(7):
            dq = np.zeros(7)
            dq[j] = eps
            pos1, rot1 = kin.compute_paddle_transform(robot, q + dq)
            dr = rot1 @ rot0.T
            omega = 0.5 * np.array([dr[2, 1] - dr[1, 2], dr[0, 2] - dr[2, 0], dr[1, 0] - dr[0, 1]])
            np.testing.assert_allclose((pos1 - pos0) / eps, jac[:3, j], atol=1e-5)
            np.testing.assert_allclose(omega / eps, jac[3:, j], atol=1e-5)


def test_mass_matrix_and_bias_match_mujoco_when_state_random(physics, kin):
    rng = np.random.default_rng(3)
    m, d = physics.model, physics.data
    full = np.zeros((m.nv, m.nv))
    for robot in range(4):
        q = rng.uniform(kin.lower, kin.upper)
        dq = rng.uniform(-2.0, 2.0, 7)
        _mj_state(physics, robot, q, dq)
        mujoco.mj_fullM(m, d, full)
        dofs = physics.dof_idx[robot]
        np.testing.assert_allclose(
            kin.compute_mass_matrix(robot, q), full[np.ix_(dofs, dofs)], atol=1e-9
        )
        np.testing.assert_allclose(kin.compute_bias(robot, q, dq), d.qfrc_bias[dofs], atol=1e-9)


def test_bias_follows_gravity_when_gravity_switched_off(physics, kin):
    q, dq = kin.ready_q, np.zeros(7)
    assert np.abs(kin.compute_bias(0, q, dq)).max() > 1.0
    kin.update_gravity(False)
    try:
        assert np.abs(kin.compute_bias(0, q, dq)).max() < 1e-12
    finally:
        kin.update_gravity(True)


def test_update_dynamics_matches_single_arm_calls_when_all_arms_move(kin):
    rng = np.random.default_rng(4)
    q = rng.uniform(kin.lower, kin.upper, size=(4, 7))
    dq = rng.uniform(-1.5, 1.5, size=(4, 7))
    kin.update_dynamics(q.copy(), dq.copy())
    for robot in range(4):
        pos, rot = kin.compute_paddle_transform(robot, q[robot])
        np.testing.assert_allclose(kin.paddle_pos[robot], pos, atol=1e-12)
        np.testing.assert_allclose(kin.paddle_rot[robot], rot, atol=1e-12)
        np.testing.assert_allclose(
            kin.jacobian[robot], kin.compute_paddle_jacobian(robot, q[robot]), atol=1e-12
        )
        mass = kin.compute_mass_matrix(robot, q[robot])
        np.testing.assert_allclose(kin.minv[robot] @ mass, np.eye(7), atol=1e-8)
        np.testing.assert_allclose(
            kin.bias[robot], kin.compute_bias(robot, q[robot], dq[robot]), atol=1e-9
        )
        np.testing.assert_allclose(
            kin.bias_acc[robot], kin.compute_paddle_bias_acc(robot, q[robot], dq[robot]), atol=1e-9
        )


def test_kinematics_rejects_bad_input_when_nan_or_unknown_robot(kin):
    with pytest.raises(ValueError, match="finite"):
        kin.compute_paddle_pose(0, [np.nan] * 7)
    with pytest.raises(ValueError, match="robot"):
        kin.compute_paddle_pose(4, kin.ready_q)
    with pytest.raises(ValueError, match="shape"):
        kin.compute_paddle_jacobian(0, [0.0] * 6)
