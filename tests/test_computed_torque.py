"""Computed torque from MuJoCo's own dynamics: the joint accelerations asked for, NaN-safe."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from control.arm import NonFiniteControl
from control.arm.computed_torque import ComputedTorque
from sim import Physics


@pytest.mark.parametrize("gravity", [True, False])
def test_the_torques_give_the_arms_the_asked_joint_accelerations(physics: Physics, gravity):
    physics.set_gravity(gravity)
    rng = np.random.default_rng(3)
    d = physics.data
    d.qvel[physics.dof_idx] = rng.uniform(-1.0, 1.0, (4, 7))  # Coriolis terms too.
    mujoco.mj_forward(physics.model, d)
    law = ComputedTorque(physics)
    ddq = rng.uniform(-3.0, 3.0, (4, 7))
    tau = law.update(ddq)
    assert np.all(np.abs(tau) < np.asarray(physics.cfg.torque_limits))  # Nothing clipped here.
    physics.set_torques(tau)
    mujoco.mj_forward(physics.model, d)
    np.testing.assert_allclose(d.qacc[physics.dof_idx], ddq, atol=1e-6)


def test_a_non_finite_acceleration_raises_and_leaves_no_torque(physics: Physics):
    law = ComputedTorque(physics)
    ddq = np.zeros((4, 7))
    ddq[2, 4] = np.nan
    with pytest.raises(NonFiniteControl, match="ddq of arm 2"):
        law.update(ddq)
    assert np.isnan(law._tau).all()  # The reused buffer holds no torque either.


def test_the_torques_are_clipped_to_the_torque_limits(physics: Physics):
    law = ComputedTorque(physics)
    tau = law.update(np.full((4, 7), 1e4))
    limits = np.asarray(physics.cfg.torque_limits)
    assert np.all(np.abs(tau) <= limits + 1e-12) and np.any(np.abs(tau) == limits)
