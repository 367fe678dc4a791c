"""Moves to rest: the follow-through after a strike and rest-to-rest moves within a budget."""

from __future__ import annotations

import numpy as np

from control.arm.joint_plan import compute_ramp_profile
from control.arm.moves import build_move_budget, compute_follow_through, compute_move_time
from control.arm.plan_config import ArmPlanConfig

CFG = ArmPlanConfig()
ACC = np.asarray(CFG.acc_limits, dtype=float)
SPEED = np.full(7, 2.0)
LOWER, UPPER = np.full(7, -2.5), np.full(7, 2.5)


def test_follow_through_stops_at_half_the_contact_speed_times_its_duration():
    dq_hit = np.array([1.5, -1.0, 0.5, 0.0, 2.0, -0.5, 1.0])
    t_f, q_f = compute_follow_through(np.zeros(7), dq_hit, acc_limits=ACC, lower=LOWER,
                                      upper=UPPER, cfg=CFG)  # fmt: skip
    assert CFG.follow_min <= t_f <= CFG.follow_max
    np.testing.assert_allclose(q_f, 0.5 * t_f * dq_hit)
    # The joint that needs the longest stop at its share of the acceleration budget sets t_f.
    need = 1.5 * np.abs(dq_hit) / (ACC * CFG.follow_acc_fraction)
    assert t_f == np.clip(need.max(), CFG.follow_min, CFG.follow_max)


def test_follow_through_near_a_limit_is_shortened_to_stop_inside_it():
    q_hit = np.zeros(7)
    q_hit[2] = UPPER[2] - 0.05
    dq_hit = np.zeros(7)
    dq_hit[2] = 0.8  # 0.5 t_f dq would pass the limit for any t_f above 0.125 s.
    t_f, q_f = compute_follow_through(q_hit, dq_hit, acc_limits=ACC, lower=LOWER, upper=UPPER,
                                      cfg=CFG)  # fmt: skip
    assert t_f < CFG.follow_min
    assert np.all(q_f <= UPPER) and q_f[2] > q_hit[2]


def test_follow_through_that_cannot_stop_before_a_limit_names_the_joint():
    q_hit, dq_hit = np.zeros(7), np.zeros(7)
    q_hit[4], dq_hit[4] = UPPER[4] - 1e-4, 3.0
    why = compute_follow_through(q_hit, dq_hit, acc_limits=ACC, lower=LOWER, upper=UPPER, cfg=CFG)
    assert why == "follow-through runs joint 5 into its limit"


def test_move_time_is_within_the_budget_and_not_much_longer_than_needed():
    budget = build_move_budget(SPEED, ACC, CFG)
    q0, q1 = np.zeros(7), np.array([1.2, -0.8, 0.3, -1.5, 0.2, 0.9, -0.4])
    dq0 = np.array([0.5, 0.0, 0.0, -0.3, 0.0, 0.0, 0.0])
    t = compute_move_time(q0, dq0, q1, budget)
    ratio = compute_ramp_profile(q0, dq0, q1, np.zeros(7), t, budget.speed, budget.acc).ratio
    assert ratio <= 1.0
    faster = compute_ramp_profile(q0, dq0, q1, np.zeros(7), 0.8 * t, budget.speed, budget.acc)
    assert faster.ratio > 1.0
    assert compute_move_time(q0, np.zeros(7), q0, budget) == CFG.min_move_time
