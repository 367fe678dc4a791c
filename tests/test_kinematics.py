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


# Largest Pinocchio-MuJoCo differences measured over 2,500 random states per arm (joints uniform
# within their limits, speeds uniform within the speed limits), and the tolerances used here (about
# 10x): paddle position 1.1e-15 m, rotation matrix entries 1.7e-15, quaternion 1.1e-15, Jacobian
# 2.6e-15 (linear 1.4e-15 m/rad, angular 2.6e-15), mass matrix 8.0e-15 kg m^2 (relative 3.6e-15),
# bias torques 8.5e-14 N m (relative 9.4e-15).
_POS_TOL, _ROT_TOL, _JAC_TOL, _MASS_TOL, _BIAS_TOL = 1e-14, 2e-14, 3e-14, 1e-13, 1e-12


def _mj_state(physics: Physics, robot: int, q, dq) -> None:
    d = physics.data
    d.qpos[physics.qpos_idx[robot]] = q
    d.qvel[physics.dof_idx[robot]] = dq
    mujoco.mj_forward(physics.model, d)


def _random_states(kin: ArenaKinematics, seed: int, count: int = 25):
    """`count` random (robot, q, dq) per arm: joints within limits, speeds within speed limits."""
    rng = np.random.default_rng(seed)
    for robot in range(4):
        for _ in range(count):
            yield robot, rng.uniform(kin.lower, kin.upper), rng.uniform(-1, 1, 7) * kin.speed_limits


def test_paddle_pose_matches_mujoco_when_joints_random(physics, kin):
    for robot, q, _ in _random_states(kin, seed=1):
        site = physics.model.site(paddle_site_name(robot)).id
        _mj_state(physics, robot, q, np.zeros(7))
        pos, rot = kin.compute_paddle_transform(robot, q)
        mj_rot = physics.data.site_xmat[site].reshape(3, 3)
        np.testing.assert_allclose(pos, physics.data.site_xpos[site], rtol=0, atol=_POS_TOL)
        np.testing.assert_allclose(rot, mj_rot, rtol=0, atol=_ROT_TOL)
        _, wxyz = kin.compute_paddle_pose(robot, q)
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, mj_rot.reshape(-1))
        assert min(np.abs(wxyz - quat).max(), np.abs(wxyz + quat).max()) < _ROT_TOL


def test_paddle_jacobian_matches_mujoco_when_joints_random(physics, kin):
    jacp, jacr = np.zeros((3, physics.model.nv)), np.zeros((3, physics.model.nv))
    for robot, q, _ in _random_states(kin, seed=5):
        _mj_state(physics, robot, q, np.zeros(7))
        mujoco.mj_jacSite(
            physics.model, physics.data, jacp, jacr, physics.model.site(paddle_site_name(robot)).id
        )
        dofs = physics.dof_idx[robot]
        np.testing.assert_allclose(
            kin.compute_paddle_jacobian(robot, q),
            np.vstack([jacp[:, dofs], jacr[:, dofs]]),
            rtol=0,
            atol=_JAC_TOL,
        )


def _vee(r: np.ndarray) -> np.ndarray:
    return 0.5 * np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])


def test_paddle_jacobian_matches_finite_differences_when_joints_random(kin):
    """Central differences: the truncation error (~eps^2) and the round-off (~1e-16 / eps) stay
    below 1e-10 (measured 8e-11 over 700 columns)."""
    rng = np.random.default_rng(2)
    eps = 1e-5
    for robot in range(4):
        q = rng.uniform(kin.lower + 0.1, kin.upper - 0.1)
        jac = kin.compute_paddle_jacobian(robot, q)
        for j in range(7):
            dq = np.zeros(7)
            dq[j] = eps
            pos1, rot1 = kin.compute_paddle_transform(robot, q + dq)
            pos0, rot0 = kin.compute_paddle_transform(robot, q - dq)
            np.testing.assert_allclose((pos1 - pos0) / (2 * eps), jac[:3, j], rtol=0, atol=1e-9)
            omega = _vee(rot1 @ rot0.T) / (2 * eps)
            np.testing.assert_allclose(omega, jac[3:, j], rtol=0, atol=1e-9)


def test_paddle_bias_acc_matches_finite_differences_when_state_random(kin):
    """``Jdot qdot`` equals ``d/dt (J(q + t qdot) qdot)`` at ``t = 0`` (central differences;
    measured relative error 4e-10)."""
    h = 1e-6
    for robot, q, dq in _random_states(kin, seed=6, count=5):
        jac_plus = kin.compute_paddle_jacobian(robot, q + h * dq)
        jac_minus = kin.compute_paddle_jacobian(robot, q - h * dq)
        expected = (jac_plus - jac_minus) @ dq / (2 * h)
        scale = max(1.0, float(np.abs(expected).max()))
        np.testing.assert_allclose(
            kin.compute_paddle_bias_acc(robot, q, dq), expected, rtol=0, atol=5e-9 * scale
        )


def test_mass_matrix_and_bias_match_mujoco_when_state_random(physics, kin):
    m, d = physics.model, physics.data
    full = np.zeros((m.nv, m.nv))
    for robot, q, dq in _random_states(kin, seed=3):
        _mj_state(physics, robot, q, dq)
        mujoco.mj_fullM(m, d, full)
        dofs = physics.dof_idx[robot]
        np.testing.assert_allclose(
            kin.compute_mass_matrix(robot, q), full[np.ix_(dofs, dofs)], rtol=0, atol=_MASS_TOL
        )
        np.testing.assert_allclose(
            kin.compute_bias(robot, q, dq), d.qfrc_bias[dofs], rtol=0, atol=_BIAS_TOL
        )


def test_bias_follows_gravity_when_gravity_switched_off(physics, kin):
    q, dq = kin.ready_q, np.zeros(7)
    assert np.abs(kin.compute_bias(0, q, dq)).max() > 1.0
    kin.update_gravity(False)
    try:
        assert np.abs(kin.compute_bias(0, q, dq)).max() < 1e-12
    finally:
        kin.update_gravity(True)


def test_update_dynamics_matches_single_arm_calls_when_all_arms_move(physics, kin):
    """The 28-DoF model gives the single-arm results: pose, bias and ``Jdot qdot`` bit for bit,
    Jacobian to 6e-16, ``Minv M - I`` to 6e-14 (measured over 1,200 arm states); and the
    four arms' terms match MuJoCo's."""
    rng = np.random.default_rng(4)
    q = rng.uniform(kin.lower, kin.upper, size=(4, 7))
    dq = rng.uniform(-1, 1, size=(4, 7)) * kin.speed_limits
    kin.update_dynamics(q.copy(), dq.copy())
    for robot in range(4):
        pos, rot = kin.compute_paddle_transform(robot, q[robot])
        np.testing.assert_allclose(kin.paddle_pos[robot], pos, rtol=0, atol=1e-15)
        np.testing.assert_allclose(kin.paddle_rot[robot], rot, rtol=0, atol=1e-15)
        np.testing.assert_allclose(
            kin.jacobian[robot], kin.compute_paddle_jacobian(robot, q[robot]), rtol=0, atol=1e-14
        )
        mass = kin.compute_mass_matrix(robot, q[robot])
        np.testing.assert_allclose(kin.minv[robot] @ mass, np.eye(7), rtol=0, atol=5e-13)
        np.testing.assert_allclose(
            kin.bias[robot], kin.compute_bias(robot, q[robot], dq[robot]), rtol=0, atol=1e-14
        )
        np.testing.assert_allclose(
            kin.bias_acc[robot],
            kin.compute_paddle_bias_acc(robot, q[robot], dq[robot]),
            rtol=0,
            atol=1e-14,
        )
    d = physics.data
    d.qpos[physics.qpos_idx], d.qvel[physics.dof_idx] = q, dq
    mujoco.mj_forward(physics.model, d)
    np.testing.assert_allclose(kin.bias, d.qfrc_bias[physics.dof_idx], rtol=0, atol=_BIAS_TOL)
    for robot in range(4):
        site = physics.model.site(paddle_site_name(robot)).id
        np.testing.assert_allclose(kin.paddle_pos[robot], d.site_xpos[site], rtol=0, atol=_POS_TOL)


def test_kinematics_rejects_bad_input_when_nan_or_unknown_robot(kin):
    with pytest.raises(ValueError, match="finite"):
        kin.compute_paddle_pose(0, [np.nan] * 7)
    with pytest.raises(ValueError, match="robot"):
        kin.compute_paddle_pose(4, kin.ready_q)
    with pytest.raises(ValueError, match="shape"):
        kin.compute_paddle_jacobian(0, [0.0] * 6)


def test_update_kinematics_fills_only_the_given_arms_bit_for_bit_when_arms_named(kin):
    """The tracker's partial update: the named arms' terms equal those of an update of all four,
    bit for bit, and the other arms' entries are left as they were."""
    rng = np.random.default_rng(5)
    q = rng.uniform(kin.lower, kin.upper, size=(4, 7))
    dq = rng.uniform(-1, 1, size=(4, 7)) * kin.speed_limits
    kin.update_kinematics(q, dq)
    full = [kin.jacobian.copy(), kin.paddle_pose.copy(), kin.bias_acc.copy()]
    for buffer in (kin.jacobian, kin.paddle_pose, kin.bias_acc):
        buffer.fill(7.0)
    kin.update_kinematics(q, dq, (1, 3))
    for got, want in zip((kin.jacobian, kin.paddle_pose, kin.bias_acc), full):
        assert np.array_equal(got[[1, 3]], want[[1, 3]])
        assert (got[[0, 2]] == 7.0).all()


def test_kinematics_passes_finite_float_arrays_through_and_checks_the_rest(kin):
    q = kin.ready_q.copy()
    assert kin._check_q(q) is q
    assert np.array_equal(kin._check_q(list(q)), q)
    with pytest.raises(ValueError, match="finite"):
        kin.compute_paddle_jacobian(0, np.full(7, np.inf))
