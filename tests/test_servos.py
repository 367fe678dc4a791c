"""The joint servos inside MuJoCo: off by default, ramping references, clamped sums, exact replays."""

from __future__ import annotations

import mujoco
import numpy as np

from control.driver import ArmDriver, ControlRate
from sim import Physics


def _joint_torques(physics: Physics) -> np.ndarray:
    """The arms' total actuator torque of the last step, (4, 7) [N m]."""
    return physics.data.qfrc_actuator[physics.dof_idx]


def test_servos_are_off_unless_engaged_and_then_pull_toward_their_references(physics):
    refs = np.zeros((4, 4, 7))
    refs[0] = physics.observe().arm_q + 0.05  # 0.05 rad ahead of every joint.
    physics.servos.set_references(refs)
    physics.step(1)
    assert not physics.servos.engaged
    assert np.all(_joint_torques(physics) == 0.0)

    physics.servos.engage(True)
    physics.servos.set_references(refs)
    state = np.stack([physics.observe().arm_q, physics.observe().arm_dq])
    expected = physics.servos.compute_torques(refs, state)
    physics.step(1)
    limits = np.asarray(physics.cfg.torque_limits)
    assert np.all(expected > 0.0)
    np.testing.assert_allclose(_joint_torques(physics), np.minimum(expected, limits), rtol=1e-12)


def test_servo_references_ramp_at_their_rates(physics):
    physics.servos.engage(True)
    refs = np.zeros((4, 4, 7))
    refs[0] = physics.observe().arm_q
    refs[2] = 0.3  # Position references move at 0.3 rad/s,
    refs[3] = -2.0  # speed references at -2 rad/s^2.
    physics.servos.set_references(refs)
    physics.step(25)
    act = physics.data.act[physics.model.actuator_actadr[physics.servos.idx]]
    t = 25 * physics.model.opt.timestep
    np.testing.assert_allclose(act[0], refs[0] + 0.3 * t, atol=1e-12)
    np.testing.assert_allclose(act[1], -2.0 * t, atol=1e-12)


def test_a_joints_total_torque_is_clamped_to_its_limit_whatever_the_motor_asks(physics):
    physics.servos.engage(True)
    refs = np.zeros((4, 4, 7))
    refs[0] = physics.observe().arm_q - 1.0  # The servos push hard one way ...
    physics.servos.set_references(refs)
    physics.set_torques(np.full((4, 7), 500.0))  # ... the motors harder the other.
    physics.step(1)
    limits = np.broadcast_to(np.asarray(physics.cfg.torque_limits), (4, 7))
    assert np.all(np.abs(_joint_torques(physics)) <= limits + 1e-9)


def test_with_servos_the_joints_get_the_law_torque_at_each_control_step(physics):
    driver = ArmDriver(physics, rate=ControlRate(period=10, servo=True, osc_window=None))
    assert physics.servos.engaged
    physics.set_arm_q(0, physics.observe().arm_q[0] + 0.05)  # Off its plan: the servos act.
    law = []
    update = driver.osc.update_from_physics
    driver.osc.update_from_physics = lambda *a: law.append(update(*a).copy()) or law[-1].copy()
    physics.step(1, control=driver.compute_torques, period=10)
    assert len(law) == 1
    motors = physics.data.ctrl[physics.act_idx]
    assert np.abs(motors[0] - law[0][0]).max() > 1.0  # The motor alone is not the law's torque,
    np.testing.assert_allclose(_joint_torques(physics), law[0], atol=1e-9)  # with the servos it is.


def test_a_snapshot_between_two_control_steps_replays_bit_for_bit_with_servos(physics):
    driver = ArmDriver(physics, rate=ControlRate(period=10, servo=True))
    physics.set_ball((0.05, 0.0, 0.8), vel=(0.3, 0.2, 0.0))

    def run(steps):
        states = []
        for _ in range(steps):
            physics.step(1, control=driver.compute_torques, period=10)
            states.append(np.concatenate([physics.data.qpos, physics.data.qvel, physics.data.act]))
        return np.array(states)

    run(13)  # Three steps after a control step: references mid-ramp.
    snap = physics.snapshot()
    first = run(40)
    physics.data.act[:] = 0.0  # The ramps come back with the restore.
    physics.restore(snap)
    second = run(40)
    assert np.array_equal(first, second)


def test_between_strikes_the_joints_get_computed_torque_and_the_servos_pull(physics):
    driver = ArmDriver(physics, rate=ControlRate(period=10, servo=True))
    physics.set_arm_q(0, physics.observe().arm_q[0] + 0.02)  # Off its plan (the ready pose).
    osc_calls = []
    update = driver.osc.update_from_physics
    driver.osc.update_from_physics = lambda *a: osc_calls.append(1) or update(*a)
    mujoco.mj_forward(physics.model, physics.data)  # MuJoCo's M and bias of this state.
    d, dof = physics.data, physics.dof_idx
    expected = d.qfrc_bias[dof] - d.qfrc_passive[dof]  # No plan: rest at the ready pose.
    gap = np.asarray(physics.cfg.ready_q) - d.qpos[physics.qpos_idx]
    expected += np.asarray(physics.cfg.servo_stiffness) * gap
    physics.step(1, control=driver.compute_torques, period=10)
    assert not osc_calls and not driver.compute_striking(physics.time)
    np.testing.assert_allclose(_joint_torques(physics), expected, atol=1e-9)
    bias = d.qfrc_bias[dof] - d.qfrc_passive[dof]
    assert np.abs(_joint_torques(physics)[0] - bias[0]).max() > 1.0  # The servos' share is real.
