"""Contact joint velocities: the paddle's linear velocity met, the approach's worst ratio least."""

from __future__ import annotations

import numpy as np
import pytest

from control import ArenaKinematics
from control.arm import ArmPlanConfig, ArmPlanner, JointPlan, PlanFailure
from control.arm.contact_velocity import compute_approach_velocity, compute_contact_velocities
from control.arm.joint_plan import compute_ramp_profile
from sim import Physics

# A gravity-on strike (from `spikeball bench strike`) whose pseudo-inverse contact velocities all
# leave joint 4 over its speed budget on the approach from the ready pose.
_HARD = dict(
    t_hit=0.3405,
    face_pos=[-0.4849, 0.6583, 0.6864],
    normal=[0.1645, -0.7537, 0.6363],
    paddle_speed=1.061,
)


@pytest.fixture(scope="module")
def kin():
    physics = Physics()
    return ArenaKinematics(physics.model, physics.cfg)


def _states(kin, n, seed=3):
    """Sampled strike states: joints near ready, a paddle velocity along the face normal."""
    rng = np.random.default_rng(seed)
    for _ in range(n):
        q = kin.ready_q + rng.uniform(-0.6, 0.6, 7)
        _, rot = kin.compute_paddle_transform(0, q)
        normal = rot[:, 2]
        yield q, normal, rng.uniform(-1.2, 1.2) * normal, rng.uniform(0.2, 0.5)


def test_approach_velocity_meets_the_paddle_velocity_and_beats_pseudo_inverse_when_over(kin):
    planner = ArmPlanner(kin)
    speed, acc = planner._speed, planner._acc
    zero = np.zeros(7)
    better = over = 0
    for q_hit, normal, vel, lead in _states(kin, 40):
        cands = compute_contact_velocities(
            kin, 0, q_hit, normal, vel, (q_hit - kin.ready_q) / lead,
            max_tilt_rate=2.0, max_residual=0.02,
        )  # fmt: skip
        profiles = [
            compute_ramp_profile(kin.ready_q, zero, q_hit, dq, lead, speed, acc) for dq in cands
        ]
        old = min(profiles, key=lambda p: p.ratio)
        dq, worst = compute_approach_velocity(
            kin, 0, q_hit, normal, vel, displacement=q_hit - kin.ready_q, dq0=zero,
            duration=lead, ramp_in=old.ramp_in, ramp_out=old.ramp_out, speed_max=speed,
            acc_max=acc, max_tilt_rate=2.0,
        )  # fmt: skip
        jac = kin.compute_paddle_jacobian(0, q_hit)
        np.testing.assert_allclose(jac[:3] @ dq, vel, atol=1e-6)
        new = compute_ramp_profile(kin.ready_q, zero, q_hit, dq, lead, speed, acc)
        if old.ratio <= 1.0:
            continue  # Within budget already: the planner keeps the pseudo-inverse's.
        over += 1
        # The min-max over the same ramps is at most the pseudo-inverse's, and so is the full
        # profile (which may pick other ramps: within budget, the smoothest).
        assert worst <= old.ratio + 1e-6
        assert new.ratio <= max(worst, 1.0) + 1e-6
        better += new.ratio < old.ratio - 1e-3
    assert over >= 20 and better == over


def test_strike_rejected_on_joint_speed_by_pseudo_inverse_is_planned_within_limits(kin):
    kin.update_gravity(True)
    zero = np.zeros(7)
    old = ArmPlanner(kin, ArmPlanConfig(approach_rounds=0))
    out = old.plan_strike(1, kin.ready_q, zero, now=0.0, **_HARD)
    assert isinstance(out, PlanFailure) and "joint 4 speed" in out.reason
    plan = ArmPlanner(kin).plan_strike(1, kin.ready_q, zero, now=0.0, **_HARD)
    assert isinstance(plan, JointPlan), plan
    q, dq, ddq = plan.sample_many(np.linspace(plan.t_start, plan.t_end, 400))
    assert (q >= kin.lower).all() and (q <= kin.upper).all()
    assert (np.abs(dq) <= 0.9 * kin.speed_limits + 1e-6).all()
    tau = np.array([kin.compute_inverse_dynamics(1, *x) for x in zip(q, dq, ddq)])
    assert (np.abs(tau) <= kin.torque_limits).all()
    q_hit, dq_hit, _ = plan.sample(_HARD["t_hit"])
    twist = kin.compute_paddle_jacobian(1, q_hit) @ dq_hit
    normal = np.asarray(_HARD["normal"]) / np.linalg.norm(_HARD["normal"])
    np.testing.assert_allclose(twist[:3], _HARD["paddle_speed"] * normal, atol=0.03)
