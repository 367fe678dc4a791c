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


def _osc_steps(physics, driver, steps: int) -> list[tuple[float, int | None]]:
    """(time [s], arm, or None for all four) of each operational-space law computed in `steps`
    physics steps."""
    ran = []
    for osc in (driver.osc, *driver.arm_oscs):
        update = osc.update_from_physics

        def timed(*args, update=update, robot=osc.robot):
            ran.append((round(physics.time, 6), robot))
            return update(*args)

        osc.update_from_physics = timed
    physics.step(steps, control=driver.compute_torques, period=driver.rate.period)
    return ran


def test_the_operational_space_law_drives_an_arm_only_around_its_own_strike_contact(physics):
    driver = ArmDriver(physics)
    q = physics.observe().arm_q
    hits = {0: 0.305, 2: 0.505}
    driver.update_plans([_still_plan(r, q[r], t_hit=hits.get(r)) for r in range(4)])
    ran = _osc_steps(physics, driver, 1000)
    before, after = driver.rate.osc_window
    assert (before, after) == (0.25, 0.05)
    # From 0.25 s before each contact to 0.05 s after it, each arm alone, the windows overlapping.
    for robot, first in ((0, 6), (2, 26)):
        times = [t for t, r in ran if r == robot]
        assert times == pytest.approx([0.01 * k for k in range(first, first + 30)])
    assert {r for _, r in ran} == {0, 2}
    # Every arm holds its plan's pose: arms 0 and 2 under the law, 1 and 3 by computed torque.
    assert np.abs(physics.observe().arm_q - q).max() < 2e-3
    assert driver.fault is None


def test_without_a_window_or_without_servos_the_operational_space_law_always_runs(physics):
    for rate in (ControlRate(osc_window=None), ControlRate(servo=False)):
        driver = ArmDriver(physics, rate=rate)
        ran = _osc_steps(physics, driver, 100)
        assert [r for _, r in ran] == [None] * 10  # The law of all four arms at every step.
        assert driver.compute_striking(physics.time) == [0, 1, 2, 3]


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
