"""The Physics owner: stepping, gravity switching, snapshot/restore exactness, divergence."""

from __future__ import annotations

import numpy as np
import pytest

from control.arm import JointPD, NonFiniteControl
from sim import Physics


def _run(physics: Physics, pd: JointPD, steps: int, period: int = 1):
    """Step under joint PD; return the stacked (qpos, qvel) trajectory and all events."""
    states, events = [], []
    for _ in range(steps):
        result = physics.step(1, control=pd.compute, period=period)
        events.extend(result.events)
        states.append(np.concatenate([physics.data.qpos, physics.data.qvel]))
    return np.array(states), events


def _spy_on_runs(physics: Physics) -> list[bool]:
    """Record whether each run of control-free substeps was kept as one MuJoCo call."""
    outcomes: list[bool] = []
    run = physics._step_untouched

    def spy(n: int) -> bool:
        outcomes.append(run(n))
        return outcomes[-1]

    physics._step_untouched = spy  # type: ignore[method-assign]
    return outcomes


def test_many_substeps_in_one_call_equal_one_at_a_time_through_contacts(physics):
    pd = JointPD(physics)
    pd.target[:, 0] += 0.4
    physics.set_ball((0.05, 0.0, 0.8), vel=(0.3, 0.2, 0.0))  # Bounces on the net.
    snap = physics.snapshot()
    one_by_one, solo_events = _run(physics, pd, 900, period=10)
    physics.restore(snap)
    outcomes = _spy_on_runs(physics)
    states, events = [], []
    for _ in range(30):
        result = physics.step(30, control=pd.compute, period=10)
        assert result.diverged is None and result.substeps == 30
        events.extend(result.events)
        states.append(np.concatenate([physics.data.qpos, physics.data.qvel]))
    assert solo_events and events == solo_events
    assert np.array_equal(np.array(states), one_by_one[29::30])
    assert True in outcomes and False in outcomes  # Runs kept, and runs with a contact put back.


def test_blow_up_inside_a_run_is_reported_at_its_substep_as_one_at_a_time(physics):
    physics.data.qvel[physics.dof_idx[1, 2]] = 1e3  # Diverges a few substeps later.
    snap = physics.snapshot()
    taken = next(k for k in range(1, 21) if physics.step(1).diverged)
    solo_state = np.concatenate([physics.data.qpos, physics.data.qvel])
    solo_warnings = physics.data.warning.number.copy()
    physics.restore(snap)  # MuJoCo's warning counters stay: the second run counts on from them.
    physics.data.warning.number[:] = 0
    outcomes = _spy_on_runs(physics)
    result = physics.step(20)
    assert result.diverged is not None and 1 < result.substeps == taken < 20
    assert outcomes == [False]
    assert np.array_equal(np.concatenate([physics.data.qpos, physics.data.qvel]), solo_state)
    assert np.array_equal(physics.data.warning.number, solo_warnings)  # Counted once, not twice.


def test_untracked_steps_equal_tracked_ones_without_events_and_end_with_the_contacts_known(
    physics,
):
    pd = JointPD(physics)
    pd.target[:, 0] += 0.4
    physics.set_ball((0.05, 0.0, 0.8), vel=(0.3, 0.2, 0.0))  # Bounces, then rolls on the ground.
    snap = physics.snapshot()
    tracked, solo_events = _run(physics, pd, 2500, period=10)
    active = physics._tracker.active
    physics.restore(snap)
    result = physics.step(2500, control=pd.compute, period=10, track=False)
    assert solo_events and result.events == () and result.diverged is None
    assert result.substeps == 2500
    assert np.array_equal(np.concatenate([physics.data.qpos, physics.data.qvel]), tracked[-1])
    assert active and physics._tracker.active == active  # Resting on something: still known.


def test_a_blow_up_in_untracked_steps_is_reported(physics):
    physics.data.qvel[physics.dof_idx[1, 2]] = 1e3  # Diverges a few substeps later.
    result = physics.step(20, track=False)
    assert result.diverged is not None and result.substeps == 20


def test_restore_then_same_controls_reproduce_the_trajectory_bit_for_bit(physics):
    pd = JointPD(physics)
    pd.target[:, 0] += 0.4  # The arms swing, so the state is far from a rest point.
    physics.set_ball((0.05, 0.0, 0.8), vel=(0.3, 0.2, 0.0))
    _run(physics, pd, 300)
    snap = physics.snapshot()
    first, first_events = _run(physics, pd, 900)  # Includes net bounces.
    assert first_events
    physics.restore(snap)
    second, second_events = _run(physics, pd, 900)
    assert np.array_equal(first, second)
    assert first_events == second_events


def test_control_is_computed_every_period_and_held_in_between(physics):
    period = 4
    pd = JointPD(physics)
    pd.target[:, 0] += 0.4
    calls: list[float] = []

    def control():
        calls.append(physics.time)
        return pd.compute()

    ctrl = []
    for _ in range(3 * period):
        physics.step(1, control=control, period=period)
        ctrl.append(physics.data.ctrl.copy())
    dt = physics.model.opt.timestep
    assert calls == pytest.approx([k * period * dt for k in range(3)])
    for k in range(3 * period):  # Torques change only at the control steps.
        assert np.array_equal(ctrl[k], ctrl[k - k % period])
    assert not np.array_equal(ctrl[0], ctrl[period])
    # A snapshot between two control steps holds the torques: the replay is exact.
    physics.step(1, control=control, period=period)
    snap = physics.snapshot()
    first, _ = _run(physics, pd, 3 * period, period)
    physics.data.ctrl[:] = 0.0  # The held torques come back with the restore.
    physics.restore(snap)
    second, _ = _run(physics, pd, 3 * period, period)
    assert np.array_equal(first, second)


def test_restore_brings_back_time_gravity_and_state_after_changes(physics):
    physics.step(10)
    snap = physics.snapshot()
    qpos = physics.data.qpos.copy()
    physics.set_gravity(False)
    physics.set_ball((1.0, 1.0, 2.0), vel=(1.0, 0.0, 0.0))
    physics.step(50)
    physics.restore(snap)
    assert physics.time == pytest.approx(snap.time)
    assert physics.gravity_on
    assert np.array_equal(physics.data.qpos, qpos)


def test_snapshot_is_an_immutable_copy(physics):
    snap = physics.snapshot()
    physics.step(20)
    assert snap.time == 0.0
    with pytest.raises(ValueError):
        snap.state[0] = 1.0
    assert snap.nbytes == snap.state.size * 8


def test_gravity_switches_off_and_on_at_run_time(physics):
    physics.set_ball((2.0, 2.0, 1.0))
    physics.set_gravity(False)
    physics.step(200)
    np.testing.assert_allclose(physics.ball_pos(), (2.0, 2.0, 1.0), atol=1e-12)
    physics.set_gravity(True)
    physics.step(200)
    assert physics.ball_pos()[2] == pytest.approx(1.0 - 0.5 * 9.81 * 0.2**2, abs=0.005)


def test_blown_up_state_is_reported_not_raised(physics):
    physics.data.qvel[physics.dof_idx[1, 2]] = np.nan
    result = physics.step(10)
    assert result.diverged is not None
    assert result.substeps <= 10


@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")
@pytest.mark.parametrize(
    ("where", "value", "name"),
    [("qpos", np.nan, "q"), ("qvel", np.inf, "dq"), ("target", np.nan, "target"),
     ("target", -np.inf, "target")],
)  # fmt: skip
def test_joint_pd_raises_instead_of_limit_torques_when_not_finite(physics, where, value, name):
    pd = JointPD(physics)
    physics.step(1, control=pd.compute)
    previous, ctrl = pd.compute(), physics.data.ctrl.copy()  # `previous` is the reused buffer.
    if where == "target":
        pd.target[1, 3] = value
    else:
        index = physics.qpos_idx[1, 3] if where == "qpos" else physics.dof_idx[1, 3]
        getattr(physics.data, where)[index] = value
    with pytest.raises(NonFiniteControl, match=rf"joint PD: non-finite {name} of arm 1;"):
        physics.step(1, control=pd.compute)
    assert np.isnan(previous).all()
    assert np.array_equal(physics.data.ctrl, ctrl)  # The arms' torques were not touched.


def test_runaway_ball_is_reported_as_divergence(physics):
    physics.set_ball((0.0, 3.0, 1.0), vel=(0.0, 200.0, 0.0))
    physics.set_gravity(False)
    result = physics.step(1)
    assert result.diverged is not None and "ball speed" in result.diverged


def test_healthy_steps_report_no_divergence_and_advance_time(physics):
    result = physics.step(25)
    assert result.diverged is None and result.substeps == 25
    assert physics.time == pytest.approx(0.025)


@pytest.mark.parametrize("bad", [(np.nan, 0, 1), (0, np.inf, 1)])
def test_non_finite_ball_state_is_rejected_and_nothing_changes(physics, bad):
    before = physics.data.qpos.copy()
    with pytest.raises(ValueError, match="finite"):
        physics.set_ball(bad)
    assert np.array_equal(physics.data.qpos, before)


def test_restore_rejects_a_snapshot_of_another_model_size(physics):
    snap = physics.snapshot()
    from dataclasses import replace

    with pytest.raises(ValueError, match="snapshot has"):
        physics.restore(replace(snap, state=snap.state[:-1]))


def test_arm_state_copies_match_the_index_arrays(physics):
    physics.data.qvel[physics.dof_idx] = np.arange(28.0).reshape(4, 7)
    q, dq = np.zeros((4, 7)), np.zeros((4, 7))
    physics.copy_arm_state(q, dq)
    obs = physics.observe()
    for got in (q, obs.arm_q):
        assert np.array_equal(got, physics.data.qpos[physics.qpos_idx])
    for got in (dq, obs.arm_dq):
        assert np.array_equal(got, physics.data.qvel[physics.dof_idx])
    obs.arm_q[:] = 9.0  # A copy: the simulation is untouched.
    assert not np.array_equal(physics.data.qpos[physics.qpos_idx], obs.arm_q)
