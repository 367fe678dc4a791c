"""Strike trajectories (quintic position, single-axis rotation) and their feasibility check."""

from __future__ import annotations

import numpy as np
import pytest

from control import (
    ArenaKinematics,
    PaddleState,
    StrikeGoal,
    build_strike_plan,
    build_strike_trajectory,
)
from control.feasibility import compute_feasibility
from control.rotations import compute_angle
from control.trajectory import compute_polynomial, compute_quintic
from sim import Physics


@pytest.fixture(scope="module")
def kin() -> ArenaKinematics:
    physics = Physics()
    return ArenaKinematics(physics.model, physics.cfg)


@pytest.fixture(scope="module")
def ready(kin) -> PaddleState:
    pos, rot = kin.compute_paddle_transform(0, kin.ready_q)
    return PaddleState(pos=pos, rot=rot)


def test_quintic_meets_boundary_values_when_sampled_at_ends():
    c = compute_quintic([0, 1, 2], [1, 0, 0], [0, 2, 0], [1, 1, 0], [0, 3, 0], [0, 0, 1], 0.7)
    p, v, a = compute_polynomial(c, np.array([0.0, 0.7]))
    np.testing.assert_allclose(p, [[0, 1, 2], [1, 1, 0]], atol=1e-12)
    np.testing.assert_allclose(v, [[1, 0, 0], [0, 3, 0]], atol=1e-12)
    np.testing.assert_allclose(a, [[0, 2, 0], [0, 0, 1]], atol=1e-9)


def test_trajectory_reaches_strike_state_when_sampled_at_t_hit(ready):
    strike = StrikeGoal(
        pos=ready.pos + [0.1, -0.1, 0.1], normal=[-0.7, -0.7, -0.2], speed=1.5, t_hit=0.5
    )
    traj = build_strike_trajectory(ready, strike, ready)
    pos, rot, vel, acc = traj.sample([0.0, strike.t_hit, traj.duration])
    np.testing.assert_allclose(pos[0], ready.pos, atol=1e-12)
    np.testing.assert_allclose(pos[1], strike.pos, atol=1e-9)
    np.testing.assert_allclose(rot[1][:, 2], strike.normal, atol=1e-9)
    np.testing.assert_allclose(vel[1, :3], strike.vel, atol=1e-9)
    np.testing.assert_allclose(vel[1, 3:], 0.0, atol=1e-9)
    np.testing.assert_allclose(pos[2], ready.pos, atol=1e-9)
    assert compute_angle(rot[2], ready.rot) < 1e-6  # arccos resolution near 0
    np.testing.assert_allclose(vel[2], 0.0, atol=1e-9)


def test_trajectory_velocity_matches_finite_differences_when_sampled_densely(ready):
    strike = StrikeGoal(
        pos=ready.pos + [0.05, 0.1, 0.1], normal=[-0.5, -0.8, 0.1], speed=1.0, t_hit=0.6
    )
    traj = build_strike_trajectory(ready, strike, ready, roll=0.4)
    t = np.linspace(0.01, traj.duration - 0.01, 50)
    h = 1e-6
    p0, r0, v, _ = traj.sample(t)
    p1, r1, _, _ = traj.sample(t + h)
    np.testing.assert_allclose((p1 - p0) / h, v[:, :3], atol=1e-4)
    dr = r1 @ np.transpose(r0, (0, 2, 1))
    omega = 0.5 * np.stack(
        [dr[:, 2, 1] - dr[:, 1, 2], dr[:, 0, 2] - dr[:, 2, 0], dr[:, 1, 0] - dr[:, 0, 1]], axis=1
    )
    np.testing.assert_allclose(omega / h, v[:, 3:], atol=1e-4)


def test_feasibility_accepts_gentle_strike_when_time_is_ample(kin, ready):
    strike = StrikeGoal(
        pos=ready.pos + [0.05, 0.05, 0.05], normal=ready.rot[:, 2], speed=0.3, t_hit=0.8
    )
    traj, verdict = build_strike_plan(kin, 0, kin.ready_q, ready, strike, ready)
    assert verdict.feasible, verdict.reason
    assert verdict.peak_speed_ratio < 0.9 and verdict.peak_torque_ratio < 0.8


def test_feasibility_rejects_strike_when_too_fast_for_joint_limits(kin, ready):
    strike = StrikeGoal(
        pos=ready.pos + [0.3, -0.4, 0.3], normal=[0.0, 0.0, -1.0], speed=2.0, t_hit=0.3
    )
    verdict = compute_feasibility(
        kin, 0, kin.ready_q, build_strike_trajectory(ready, strike, ready)
    )
    assert not verdict.feasible
    assert verdict.reason


def test_feasibility_rejects_strike_when_out_of_reach(kin, ready):
    strike = StrikeGoal(pos=[3.0, 3.0, 0.5], normal=[-1.0, 0.0, 0.0], speed=1.0, t_hit=0.5)
    verdict = compute_feasibility(
        kin, 0, kin.ready_q, build_strike_trajectory(ready, strike, ready)
    )
    assert not verdict.feasible and "reach" in verdict.reason


def test_strike_state_rejects_bad_input_when_nan_or_inf():
    with pytest.raises(ValueError, match="pos"):
        StrikeGoal(pos=[np.nan, 0, 0], normal=[1, 0, 0], speed=1.0, t_hit=0.5)
    with pytest.raises(ValueError, match="normal"):
        StrikeGoal(pos=[0, 0, 0], normal=[np.inf, 0, 0], speed=1.0, t_hit=0.5)
    with pytest.raises(ValueError, match="speed"):
        StrikeGoal(pos=[0, 0, 0], normal=[1, 0, 0], speed=np.nan, t_hit=0.5)
    with pytest.raises(ValueError, match="t_hit"):
        StrikeGoal(pos=[0, 0, 0], normal=[1, 0, 0], speed=1.0, t_hit=np.inf)


def test_feasibility_rejects_unknown_robot_when_index_out_of_range(kin, ready):
    strike = StrikeGoal(pos=ready.pos, normal=ready.rot[:, 2], speed=0.0, t_hit=0.5)
    with pytest.raises(ValueError, match="robot"):
        compute_feasibility(kin, 9, kin.ready_q, build_strike_trajectory(ready, strike, ready))
