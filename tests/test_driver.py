"""The arm driver's two laws: operational space around a strike's contact, computed torque between."""

from __future__ import annotations

import numpy as np
import pytest

from control.arm import JointPlan
from control.driver import ArmDriver, ControlRate


def _still_plan(robot: int, q, *, t_hit: float | None) -> JointPlan:
    """A plan holding `q` from 0 to 2 s, with a strike contact at `t_hit` [s] (or none)."""
    coeffs = np.zeros((1, 6, 7))
    coeffs[0, 0] = q
    return JointPlan(robot=robot, t_start=0.0, t_hit=t_hit, t_end=2.0, knots=np.array([0.0, 2.0]),
                     coeffs=coeffs)  # fmt: skip


def _osc_steps(physics, driver, steps: int) -> list[float]:
    """Times [s] of the control steps in `steps` physics steps at which the OSC law ran."""
    ran = []
    update = driver.osc.update_from_physics
    driver.osc.update_from_physics = lambda *a: ran.append(physics.time) or update(*a)
    physics.step(steps, control=driver.compute_torques, period=driver.rate.period)
    return ran


def test_the_operational_space_law_runs_only_around_a_strike_contact(physics):
    driver = ArmDriver(physics)
    q = physics.observe().arm_q
    driver.update_plans([_still_plan(r, q[r], t_hit=0.505 if r == 2 else None) for r in range(4)])
    ran = _osc_steps(physics, driver, 1000)
    before, after = driver.rate.osc_window
    assert ran == pytest.approx([0.01 * k for k in range(26, 56)])  # 0.25 s before to 0.05 after
    assert (before, after) == (0.25, 0.05)
    assert driver.fault is None


def test_without_a_window_or_without_servos_the_operational_space_law_always_runs(physics):
    for rate in (ControlRate(osc_window=None), ControlRate(servo=False)):
        driver = ArmDriver(physics, rate=rate)
        assert len(_osc_steps(physics, driver, 100)) == 10


def test_arms_between_strikes_hold_their_plan_under_computed_torque(physics):
    driver = ArmDriver(physics)
    q = physics.observe().arm_q + 0.1  # Every arm 0.1 rad off its plan's pose at first.
    driver.update_plans([_still_plan(r, q[r], t_hit=None) for r in range(4)])
    assert _osc_steps(physics, driver, 1500) == []
    assert np.abs(physics.observe().arm_q - q).max() < 2e-3
    assert np.abs(physics.observe().arm_dq).max() < 1e-2


@pytest.mark.parametrize("window", [(0.1,), (-0.1, 0.05), (0.1, float("nan"))])
def test_a_bad_window_names_itself(window):
    with pytest.raises(ValueError, match="osc_window"):
        ControlRate(osc_window=window)
