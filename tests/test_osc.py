"""The operational-space controller on the real MuJoCo arena."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from control import ArenaKinematics
from control.arm import NonFiniteControl, OperationalSpaceController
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


def test_osc_escapes_singular_pose_without_whipping_when_target_above(setup):
    """Arm 3 starts nearly stretched (elbow at its limit): ``J M^-1 J^T`` is nearly singular and
    only the damping of Lambda bounds the torques. Measured with the default gains: 116-128 of
    1500 steps saturated, peak joint speed 2.7x the speed limit, settled 4.4 cm from the target
    (out of reach with that orientation); with 10x less damping 248 steps, 4.4x."""
    physics, osc = setup
    physics.reset()
    straight = np.zeros(7)
    straight[3] = -0.07  # elbow at its limit, wrist straight: (nearly) stretched
    physics.set_arm_q(3, straight)
    targets = osc.build_targets()
    start = targets.pos[3].copy()
    targets.set(3, pos=start + [0.0, 0.0, 0.3], rot=targets.rot[3])
    saturated, top_speed = 0, 0.0
    for _ in range(1500):
        tau = osc.update_from_physics(physics, targets)  # Raises on a NaN or an infinity.
        saturated += bool((np.abs(tau[3]) >= osc.kin.torque_limits - 1e-9).any())
        physics.set_torques(tau)
        physics.step(1)
        dq = physics.data.qvel[physics.dof_idx[3]]
        top_speed = max(top_speed, float(np.max(np.abs(dq) / osc.kin.speed_limits)))
    mujoco.mj_forward(physics.model, physics.data)
    assert saturated < 200
    assert top_speed < 3.5
    assert np.linalg.norm(_site(physics, 3)[0] - targets.pos[3]) < 0.05
    assert np.abs(physics.data.qvel[physics.dof_idx[3]]).max() < 0.01  # settled
    q = physics.data.qpos[physics.qpos_idx[3]]
    assert (q >= osc.kin.lower - 0.05).all() and (q <= osc.kin.upper + 0.05).all()
    for robot in range(3):
        assert np.linalg.norm(_site(physics, robot)[0] - targets.pos[robot]) < 1e-6


_NON_FINITE = pytest.mark.parametrize(
    "value", [np.nan, np.inf, -np.inf], ids=["nan", "inf", "-inf"]
)
_INVALID_OK = pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")


def _assert_no_torques(osc, call, match):
    """`call` raises `NonFiniteControl` matching `match` (no torque at all is returned), the
    reused output array then holds NaN, and the controller works again with finite input."""
    previous = osc.update(np.tile(osc.kin.ready_q, (4, 1)), np.zeros((4, 7)), osc.build_targets())
    with pytest.raises(NonFiniteControl, match=match):
        call()
    assert np.isnan(previous).all()
    tau = osc.update(np.tile(osc.kin.ready_q, (4, 1)), np.zeros((4, 7)), osc.build_targets())
    assert np.isfinite(tau).all() and (np.abs(tau) < 0.5 * osc.kin.torque_limits).all()


@_INVALID_OK
@_NON_FINITE
@pytest.mark.parametrize("name", ["q", "dq"])
def test_osc_raises_instead_of_torques_when_state_not_finite(setup, name, value):
    _, osc = setup
    targets = osc.build_targets()
    state = {"q": np.tile(osc.kin.ready_q, (4, 1)), "dq": np.zeros((4, 7))}
    state[name][2, 4] = value
    _assert_no_torques(
        osc, lambda: osc.update(state["q"], state["dq"], targets), rf"non-finite {name} of arm 2;"
    )


@_INVALID_OK
@_NON_FINITE
@pytest.mark.parametrize("name", ["pos", "rot", "vel", "acc", "posture"])
def test_osc_raises_instead_of_torques_when_target_not_finite(setup, name, value):
    """Written straight into the arrays, as trajectory playback does, past `PaddleTargets.set`."""
    _, osc = setup
    targets = osc.build_targets()
    getattr(targets, name)[1].flat[2] = value
    q, dq = np.tile(osc.kin.ready_q, (4, 1)), np.zeros((4, 7))
    _assert_no_torques(
        osc, lambda: osc.update(q, dq, targets), rf"non-finite targets\.{name} of arm 1;"
    )


@_INVALID_OK
@pytest.mark.parametrize("field", ["qpos", "qvel"])
def test_osc_raises_instead_of_torques_when_physics_state_not_finite(setup, field):
    physics, osc = setup
    physics.reset()
    targets = osc.build_targets()
    idx = (physics.qpos_idx if field == "qpos" else physics.dof_idx)[0][5]
    getattr(physics.data, field)[idx] = np.nan
    try:
        name = "q" if field == "qpos" else "dq"
        _assert_no_torques(
            osc, lambda: osc.update_from_physics(physics, targets), rf"non-finite {name} of arm 0;"
        )
    finally:
        physics.reset()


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


def test_linalg_clip_equals_maximum_then_minimum_and_keeps_nan():
    from control.linalg import clip

    x = np.array([np.nan, np.inf, -np.inf, -2.0, -0.0, 0.3, 2.0])
    lo, hi = np.full(7, -1.5), np.full(7, 1.5)
    out = np.empty(7)
    clip(x, lo, hi, out=out)
    expected = np.minimum(np.maximum(x, lo), hi)
    assert np.array_equal(out, expected, equal_nan=True) and np.isnan(out[0])
