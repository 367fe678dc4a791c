"""The operational-space controller on the real MuJoCo arena."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from control import ArenaKinematics
from control.arm import OperationalSpaceController
from control.rotations import compute_angle, compute_exp
from sim import Physics, paddle_site_name


@pytest.fixture(scope="module")
def setup():
    physics = Physics()
    kin = ArenaKinematics(physics.model, physics.cfg)
    return physics, OperationalSpaceController(kin)


def _run(physics, osc, targets, steps):
    peak = 0.0
    for _ in range(steps):
        tau = osc.update_from_physics(physics, targets)
        peak = max(peak, float(np.max(np.abs(tau) / osc.kin.torque_limits)))
        assert np.isfinite(tau).all()
        physics.set_torques(tau)
        physics.step(1)
    mujoco.mj_forward(physics.model, physics.data)
    return peak


def _site(physics, robot):
    sid = physics.model.site(paddle_site_name(robot)).id
    return physics.data.site_xpos[sid].copy(), physics.data.site_xmat[sid].reshape(3, 3).copy()


def test_osc_holds_ready_pose_without_drift_when_gravity_on(setup):
    physics, osc = setup
    physics.reset()
    physics.set_ball((5.0, 5.0, 0.1))
    targets = osc.build_targets()
    _run(physics, osc, targets, 1000)
    q = physics.data.qpos[physics.qpos_idx]
    assert np.abs(q - osc.kin.ready_q).max() < 1e-6
    for robot in range(4):
        assert np.linalg.norm(_site(physics, robot)[0] - targets.pos[robot]) < 1e-6


def test_osc_converges_when_step_to_reachable_pose(setup):
    physics, osc = setup
    physics.reset()
    targets = osc.build_targets()
    goal_pos = targets.pos[1] + np.array([0.06, -0.04, 0.06])
    goal_rot = compute_exp(np.array([0.0, 0.3, 0.2])) @ targets.rot[1]
    targets.set(1, pos=goal_pos, rot=goal_rot)
    peak = _run(physics, osc, targets, 1500)
    pos, rot = _site(physics, 1)
    assert np.linalg.norm(pos - goal_pos) < 2e-3  # regularised Lambda leaves ~0.5 mm
    assert compute_angle(rot, goal_rot) < np.radians(0.5)
    assert peak <= 1.0 + 1e-12
    # The other arms were not disturbed.
    assert np.linalg.norm(_site(physics, 0)[0] - targets.pos[0]) < 1e-4


def test_osc_follows_gravity_when_switched_off(setup):
    physics, osc = setup
    physics.reset()
    physics.set_gravity(False)
    targets = osc.build_targets()
    try:
        _run(physics, osc, targets, 300)
        assert not osc.gravity_on
        assert np.abs(physics.data.qpos[physics.qpos_idx] - osc.kin.ready_q).max() < 1e-6
    finally:
        physics.set_gravity(True)


def test_osc_saturates_without_nan_when_target_out_of_reach(setup):
    physics, osc = setup
    physics.reset()
    targets = osc.build_targets()
    clamped = targets.set(2, pos=[-5.0, -5.0, 3.0], rot=targets.rot[2], vel=[3.0, 0.0, 0.0])
    assert clamped and targets.clamped[2]
    assert np.linalg.norm(targets.pos[2] - osc.kin.shoulders[2]) <= osc.kin.reach + 1e-9
    peak = _run(physics, osc, targets, 800)
    assert peak <= 1.0 + 1e-12
    q = physics.data.qpos[physics.qpos_idx[2]]
    assert np.isfinite(q).all()
    assert (q >= osc.kin.lower - 0.05).all() and (q <= osc.kin.upper + 0.05).all()


def test_osc_stays_finite_when_arm_at_singular_pose(setup):
    physics, osc = setup
    physics.reset()
    straight = np.zeros(7)
    straight[3], straight[5] = -0.07, 0.0  # elbow and wrist (nearly) stretched
    physics.set_arm_q(3, straight)
    targets = osc.build_targets()
    targets.set(3, pos=targets.pos[3] + [0.0, 0.0, 0.3], rot=targets.rot[3])
    peak = _run(physics, osc, targets, 300)
    assert peak <= 1.0 + 1e-12


def test_targets_reject_bad_input_when_nan_or_unknown_robot(setup):
    _, osc = setup
    targets = osc.build_targets()
    before = targets.pos.copy()
    with pytest.raises(ValueError, match="finite"):
        targets.set(0, pos=[np.nan, 0.0, 0.5], wxyz=[1.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="finite"):
        targets.set(0, pos=[0.5, 0.5, 0.5], wxyz=[1.0, 0.0, 0.0, 0.0], vel=[np.inf, 0.0, 0.0])
    with pytest.raises(ValueError, match="robot"):
        targets.set(7, pos=[0.5, 0.5, 0.5], wxyz=[1.0, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(targets.pos, before)
