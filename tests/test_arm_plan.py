"""The joint-space strike planner and the paddle tracker, on the real arena (MuJoCo + Pinocchio)."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from control import ArenaKinematics
from control.arm import (
    ArmPlanner,
    JointPlan,
    OperationalSpaceController,
    PaddleTracker,
    PlanFailure,
)
from control.arm.joint_plan import (
    _RAMP_FRACTIONS,
    build_joint_plan,
    compute_ramp_pieces,
    compute_ramp_profile,
)
from sim import Physics, paddle_site_name


@pytest.fixture(scope="module")
def setup():
    physics = Physics()
    kin = ArenaKinematics(physics.model, physics.cfg)
    return physics, kin, ArmPlanner(kin)


def _strike(kin, robot=0):
    """A strike the arm can do from the ready pose: a bit forward, facing the net, 0.6 m/s."""
    pos, rot = kin.compute_paddle_transform(robot, kin.ready_q)
    normal = rot[:, 2] + np.array([0.0, 0.0, 0.3])
    return dict(
        face_pos=pos + 0.08 * rot[:, 2] + [0.0, 0.0, 0.05],
        normal=normal / np.linalg.norm(normal),
        paddle_speed=0.6,
        t_hit=0.5,
    )


def _face(kin, robot, q, normal, thickness):
    """Face centre and unit normal of the face pointing along `normal` (either side)."""
    pos, rot = kin.compute_paddle_transform(robot, q)
    side = 1.0 if rot[:, 2] @ normal >= 0 else -1.0
    return pos - (0.0 if side > 0 else thickness) * rot[:, 2], side * rot[:, 2]


def test_ik_reaches_position_and_normal_when_pose_is_reachable(setup):
    physics, kin, planner = setup
    q_true = kin.ready_q + np.array([0.4, 0.2, -0.3, 0.3, 0.2, -0.2, 0.5])
    pos, rot = kin.compute_paddle_transform(1, q_true)
    q, residual = planner.compute_ik(1, pos, rot[:, 2], kin.ready_q)
    face, n = _face(kin, 1, q, rot[:, 2], physics.cfg.paddle.thickness)
    assert residual < 1e-3
    assert np.linalg.norm(face - pos) < 1e-3
    assert math.degrees(math.acos(min(1.0, n @ rot[:, 2]))) < 0.5
    assert (q > kin.lower).all() and (q < kin.upper).all()


def test_strike_plan_meets_the_strike_state_at_t_hit_in_its_reference(setup):
    physics, kin, planner = setup
    s = _strike(kin)
    plan = planner.plan_strike(0, kin.ready_q, np.zeros(7), now=1.0, **{**s, "t_hit": 1.5})
    assert isinstance(plan, JointPlan), plan
    assert plan.t_start == 1.0 and plan.t_hit == 1.5 and plan.t_end > 1.5
    q, dq, _ = plan.sample(1.5)
    face, n = _face(kin, 0, q, s["normal"], physics.cfg.paddle.thickness)
    np.testing.assert_allclose(face, s["face_pos"], atol=2e-3)
    assert n @ s["normal"] > math.cos(math.radians(1.5))
    twist = kin.compute_paddle_jacobian(0, q) @ dq
    np.testing.assert_allclose(twist[:3], s["paddle_speed"] * s["normal"], atol=0.03)


def test_strike_plan_stays_within_joint_speed_and_torque_limits(setup):
    _, kin, planner = setup
    plan = planner.plan_strike(0, kin.ready_q, np.zeros(7), now=0.0, **_strike(kin))
    assert isinstance(plan, JointPlan), plan
    times = np.linspace(plan.t_start, plan.t_end + 0.1, 400)
    q, dq, ddq = plan.sample_many(times)
    assert (q >= kin.lower).all() and (q <= kin.upper).all()
    assert (np.abs(dq) <= kin.speed_limits).all()
    tau = np.array([kin.compute_inverse_dynamics(0, *x) for x in zip(q, dq, ddq)])
    assert (np.abs(tau) <= kin.torque_limits).all()
    # Ends at rest at the ready pose.
    np.testing.assert_allclose(q[-1], kin.ready_q, atol=1e-9)
    np.testing.assert_allclose(dq[-1], 0.0, atol=1e-12)


def test_joint_plan_is_smooth_when_crossing_its_knots(setup):
    _, kin, planner = setup
    plan = planner.plan_strike(0, kin.ready_q, np.zeros(7), now=0.0, **_strike(kin))
    assert isinstance(plan, JointPlan)
    for t in plan.knots[1:-1]:
        before, after = plan.sample(t - 1e-9), plan.sample(t + 1e-9)
        for a, b in zip(before, after):
            np.testing.assert_allclose(a, b, atol=1e-5)
    t = np.linspace(0.01, plan.t_end - 0.01, 40)
    h = 1e-6
    q0, dq0, ddq0 = plan.sample_many(t)
    q1, dq1, _ = plan.sample_many(t + h)
    np.testing.assert_allclose((q1 - q0) / h, dq0, atol=1e-4)
    np.testing.assert_allclose((dq1 - dq0) / h, ddq0, atol=2e-3)


def test_executed_strike_reaches_pose_and_velocity_at_t_hit_in_mujoco(setup):
    physics, kin, planner = setup
    physics.reset()
    physics.set_ball((0.0, 0.0, 1.0))
    osc = OperationalSpaceController(kin)
    tracker = PaddleTracker(kin)
    targets = osc.build_targets()
    s = _strike(kin)
    plan = planner.plan_strike(0, kin.ready_q, np.zeros(7), now=0.0, **s)
    assert isinstance(plan, JointPlan)
    holds = [
        planner.plan_move(r, kin.ready_q, np.zeros(7), now=0.0, q_goal=kin.ready_q)
        for r in (1, 2, 3)
    ]

    def control():
        tracker.update_targets([plan, *holds], physics.data.time, targets)
        return osc.update_from_physics(physics, targets)

    result = physics.step(round(s["t_hit"] / physics.model.opt.timestep), control=control)
    assert result.diverged is None
    m, d = physics.model, physics.data
    mujoco.mj_forward(m, d)
    site = m.site(paddle_site_name(0)).id
    vel6 = np.zeros(6)
    mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_SITE, site, vel6, 0)
    rot = d.site_xmat[site].reshape(3, 3)
    side = 1.0 if rot[:, 2] @ s["normal"] >= 0 else -1.0
    face = d.site_xpos[site] - (0.0 if side > 0 else physics.cfg.paddle.thickness) * rot[:, 2]
    assert np.linalg.norm(face - s["face_pos"]) < 0.02
    assert side * rot[:, 2] @ s["normal"] > math.cos(math.radians(5.0))
    assert np.linalg.norm(vel6[3:] - s["paddle_speed"] * s["normal"]) < 0.2


def test_tracker_targets_are_the_plan_forward_kinematics(setup):
    _, kin, planner = setup
    osc = OperationalSpaceController(kin)
    targets = osc.build_targets()
    plan = planner.plan_strike(2, kin.ready_q, np.zeros(7), now=0.0, **_strike(kin, 2))
    assert isinstance(plan, JointPlan)
    before = targets.pos[0].copy()
    PaddleTracker(kin).update_targets([plan], 0.3, targets)
    q, dq, _ = plan.sample(0.3)
    pos, rot = kin.compute_paddle_transform(2, q)
    np.testing.assert_allclose(targets.pos[2], pos, atol=1e-12)
    np.testing.assert_allclose(targets.rot[2], rot, atol=1e-12)
    np.testing.assert_allclose(targets.vel[2], kin.compute_paddle_jacobian(2, q) @ dq, atol=1e-12)
    np.testing.assert_allclose(targets.posture[2], q)
    np.testing.assert_array_equal(targets.pos[0], before)  # Arms without a plan are untouched.


@pytest.mark.parametrize(
    ("change", "words"),
    [
        ({"t_hit": 0.05}, "too soon"),
        ({"face_pos": [3.0, 3.0, 0.5]}, "out of reach"),
        ({"t_hit": 0.15, "face_pos": [0.55, 1.5, 0.3]}, "too fast"),
    ],
)
def test_infeasible_strike_gives_plan_failure_with_reason(setup, change, words):
    _, kin, planner = setup
    s = {**_strike(kin), **change}
    out = planner.plan_strike(0, kin.ready_q, np.zeros(7), now=0.0, **s)
    assert isinstance(out, PlanFailure)
    assert words in out.reason


def test_ramp_profile_peak_speed_is_never_below_the_mean_speed():
    # The planner drops a strike pose whose mean joint speed is over budget without profiling it.
    rng = np.random.default_rng(7)
    speed_max, acc_max = np.full(7, 2.0), np.full(7, 10.0)
    for _ in range(300):
        q0, q1 = rng.uniform(-2, 2, 7), rng.uniform(-2, 2, 7)
        v0, v1 = rng.uniform(-3, 3, 7), rng.uniform(-3, 3, 7)
        duration = rng.uniform(0.1, 1.5)
        profile = compute_ramp_profile(q0, v0, q1, v1, duration, speed_max, acc_max)
        mean = np.abs(q1 - q0) / (duration * speed_max)
        assert np.all(profile.speed_ratio >= mean * (1 - 1e-12))


def test_strike_whose_joint_must_average_over_its_speed_limit_is_too_fast(setup):
    _, kin, planner = setup
    q_hit = kin.ready_q.copy()
    q_hit[1] += 1.0  # Joint 2 by 1 rad in 0.2 s: 5 rad/s on average, over its 2.175 rad/s.
    out = planner._strike_from_pose(0, kin.ready_q, np.zeros(7), 0.0, 0.2, q_hit, 1.0,
                                    np.array([0.0, 0.0, 1.0]), 0.5, kin.ready_q)  # fmt: skip
    assert isinstance(out, PlanFailure)
    assert out.reason.startswith("too fast: joint 2 speed 5.00 rad/s on average")


@pytest.mark.parametrize(
    "change",
    [
        {"robot": 4},
        {"robot": -1},
        {"face_pos": [np.nan, 0.0, 0.5]},
        {"normal": [0.0, 0.0, 0.0]},
        {"normal": [np.inf, 0.0, 0.0]},
        {"paddle_speed": np.nan},
        {"t_hit": np.inf},
        {"q0": np.full(7, np.nan)},
        {"dq0": np.zeros(6)},
    ],
)
def test_bad_strike_input_raises_value_error(setup, change):
    _, kin, planner = setup
    args = {"robot": 0, "q0": kin.ready_q, "dq0": np.zeros(7), "now": 0.0, **_strike(kin)}
    args.update(change)
    robot, q0, dq0 = args.pop("robot"), args.pop("q0"), args.pop("dq0")
    with pytest.raises(ValueError):
        planner.plan_strike(robot, q0, dq0, **args)


def test_bad_move_input_raises_value_error(setup):
    _, kin, planner = setup
    with pytest.raises(ValueError, match="robot"):
        planner.plan_move(7, kin.ready_q, np.zeros(7), now=0.0, q_goal=kin.ready_q)
    with pytest.raises(ValueError, match="q_goal"):
        planner.plan_move(0, kin.ready_q, np.zeros(7), now=0.0, q_goal=[np.nan] * 7)
    with pytest.raises(ValueError, match="duration"):
        planner.plan_move(0, kin.ready_q, np.zeros(7), now=0.0, q_goal=kin.ready_q, duration=-1)


def test_move_ends_at_goal_at_rest_and_within_speed_limits(setup):
    _, kin, planner = setup
    goal = kin.ready_q + np.array([1.0, -0.3, 0.4, 0.5, -0.6, 0.3, -1.0])
    dq0 = np.array([0.5, 0.0, -0.3, 0.0, 0.2, 0.0, 0.0])
    plan = planner.plan_move(3, kin.ready_q, dq0, now=2.0, q_goal=goal)
    assert plan.t_hit is None and plan.robot == 3
    q, dq, ddq = plan.sample(2.0)
    np.testing.assert_allclose(q, kin.ready_q, atol=1e-12)
    np.testing.assert_allclose(dq, dq0, atol=1e-12)
    for t in (plan.t_end, plan.t_end + 5.0):
        q, dq, ddq = plan.sample(t)
        np.testing.assert_allclose(q, goal, atol=1e-9)
        np.testing.assert_array_equal(dq, 0.0)
        np.testing.assert_array_equal(ddq, 0.0)
    _, dqs, _ = plan.sample_many(np.linspace(2.0, plan.t_end, 200))
    assert (np.abs(dqs) <= kin.speed_limits).all()
    assert plan.t_end - 2.0 < 3.0


def _shared_ramp_ratio(q0, v0, q1, v1, T, speed, acc) -> float:
    """The best worst ratio with one pair of ramp lengths for all joints (the grid's)."""
    best = math.inf
    for fa in _RAMP_FRACTIONS:
        for fb in _RAMP_FRACTIONS:
            if fa + fb > 1.0 + 1e-9:
                continue
            ta, tb = fa * T, fb * T
            vc = (q1 - q0 - 0.5 * v0 * ta - 0.5 * v1 * tb) / (T - 0.5 * ta - 0.5 * tb)
            peak = np.maximum(np.maximum(np.abs(v0), np.abs(v1)), np.abs(vc)) / speed
            a = 1.5 * np.maximum(np.abs(vc - v0) / ta, np.abs(v1 - vc) / tb) / acc
            best = min(best, float(max(peak.max(), a.max())))
    return best


def test_ramp_profile_per_joint_is_no_worse_than_shared_ramps_and_its_pieces_are_exact():
    rng = np.random.default_rng(0)
    for _ in range(20):
        q0, v0, q1, v1 = rng.normal(size=(4, 7))
        T = float(rng.uniform(0.2, 1.0))
        speed, acc = np.full(7, 3.0), np.full(7, 30.0)
        profile = compute_ramp_profile(q0, v0, q1, v1, T, speed, acc)
        # Within budget whenever shared ramps are (each joint then takes its smoothest), and
        # otherwise no further over it.
        shared = _shared_ramp_ratio(q0, v0, q1, v1, T, speed, acc)
        assert profile.ratio <= max(shared, 1.0) + 1e-12
        plan = build_joint_plan(0, 0.0, compute_ramp_pieces(q0, v0, q1, v1, profile))
        assert plan.knots.size >= 4 and np.isclose(plan.t_end, T)
        q, dq, ddq = plan.sample_many(np.linspace(0.0, T - 1e-9, 200))
        # Each joint: velocity within the peaks of its own profile, start and end states met.
        peak = np.maximum(np.maximum(np.abs(v0), np.abs(v1)), np.abs(profile.cruise))
        assert (np.abs(dq) <= peak + 1e-9).all()
        np.testing.assert_allclose(q[0], q0, atol=1e-12)
        np.testing.assert_allclose(dq[0], v0, atol=1e-12)
        np.testing.assert_allclose(plan.sample(T - 1e-12)[0], q1, atol=1e-9)
        np.testing.assert_allclose(plan.sample(T - 1e-12)[1], v1, atol=1e-9)
        ramp_acc = 1.5 * np.maximum(
            np.abs(profile.cruise - v0) / profile.ramp_in,
            np.abs(v1 - profile.cruise) / profile.ramp_out,
        )
        assert (np.abs(ddq) <= ramp_acc + 1e-6).all()


def test_inverse_kinematics_solves_each_row_of_a_batch_as_on_its_own(setup):
    from control.arm.ik import IkConfig, compute_pose_ik

    _, kin, _ = setup
    rng = np.random.default_rng(3)
    cfg = IkConfig()
    pos, rot = kin.compute_paddle_transform(1, kin.ready_q)
    face = pos + rng.normal(0.0, 0.08, (4, 3))
    normal = rot[:, 2] + rng.normal(0.0, 0.3, (4, 3))
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    seeds = kin.ready_q + rng.normal(0.0, 0.4, (4, 7))
    q, pos_err, angle = compute_pose_ik(kin, 1, face, normal, seeds, q_ref=kin.ready_q, cfg=cfg)
    for i in range(4):
        alone = compute_pose_ik(kin, 1, face[i : i + 1], normal[i : i + 1], seeds[i : i + 1],
                                q_ref=kin.ready_q, cfg=cfg)  # fmt: skip
        assert np.array_equal(alone[0][0], q[i])
        assert (alone[1][0], alone[2][0]) == (pos_err[i], angle[i])
    assert (pos_err < cfg.pos_tolerance).sum() >= 2  # Most rows converge, at their own pace.


def test_sampling_many_times_gives_each_sample_bit_for_bit():
    q0, q1, v0 = np.zeros(7), np.linspace(-1.0, 1.0, 7), np.full(7, 0.3)
    profile = compute_ramp_profile(q0, v0, q1, 0 * q1, 0.9, np.full(7, 2.0), np.full(7, 10.0))
    plan = build_joint_plan(2, 1.0, compute_ramp_pieces(q0, v0, q1, 0 * q1, profile), t_hit=1.4)
    times = np.concatenate([[0.5, plan.t_end, plan.t_end + 1.0], np.linspace(1.0, 1.9, 37)])
    q, dq, ddq = plan.sample_many(times)
    for k, t in enumerate(times):
        one = plan.sample(float(t))
        assert all(np.array_equal(a, b[k]) for a, b in zip(one, (q, dq, ddq)))
    assert np.array_equal(q[0], q0) and np.array_equal(q[2], plan.sample(plan.t_end)[0])


def test_inverse_kinematics_gives_up_a_seed_that_does_not_converge_and_lets_others_settle(setup):
    from control.arm.ik import IkConfig, compute_pose_ik

    _, kin, _ = setup
    pos, rot = kin.compute_paddle_transform(0, kin.ready_q)
    far = kin.shoulders[0] + np.array([3.0, 0.0, 0.0])  # Far out of reach.
    face, normal = np.array([pos + 0.02 * rot[:, 2], far]), np.array([rot[:, 2], rot[:, 2]])
    seeds = np.array([kin.ready_q, kin.ready_q])
    calls = []
    frame = kin.compute_paddle_frame
    kin.compute_paddle_frame = lambda robot, q: calls.append(q.copy()) or frame(robot, q)
    try:
        cfg = IkConfig(give_up=10, iterations=40)
        q, pos_err, _ = compute_pose_ik(kin, 0, face, normal, seeds, q_ref=kin.ready_q, cfg=cfg)
    finally:
        del kin.compute_paddle_frame
    assert pos_err[0] < cfg.pos_tolerance and pos_err[1] > 1.0
    # The far row stopped at the tenth iteration; the near one converged and settled before it.
    assert len(calls) <= 2 * cfg.give_up


def _same_plan(a, b) -> bool:
    return (
        isinstance(a, JointPlan)
        and isinstance(b, JointPlan)
        and (a.t_start, a.t_hit, a.t_end) == (b.t_start, b.t_hit, b.t_end)
        and np.array_equal(a.knots, b.knots)
        and np.array_equal(a.coeffs, b.coeffs)
    )


def test_strike_asked_again_is_answered_from_memory_with_the_plan_computed_anew(setup):
    _, kin, _ = setup
    planner = ArmPlanner(kin)
    s = _strike(kin)
    first = planner.plan_strike(0, kin.ready_q, np.zeros(7), now=0.0, **s)
    hits = planner._poses.hits, planner._strikes.hits
    again = planner.plan_strike(0, kin.ready_q, np.zeros(7), now=0.0, **s)
    assert (planner._poses.hits, planner._strikes.hits) == (hits[0] + 1, hits[1] + 1)
    fresh = ArmPlanner(kin).plan_strike(0, kin.ready_q, np.zeros(7), now=0.0, **s)
    assert _same_plan(first, again) and _same_plan(again, fresh)
    # Another contact time is another question: computed, not remembered.
    later = planner.plan_strike(0, kin.ready_q, np.zeros(7), now=0.0, **{**s, "t_hit": 0.6})
    assert planner._strikes.hits == hits[1] + 1 and later.t_hit == 0.6
    planner.forget()
    planner.plan_strike(0, kin.ready_q, np.zeros(7), now=0.0, **s)
    assert planner._strikes.hits == hits[1] + 1


def test_strike_asked_again_after_gravity_changed_is_planned_for_the_new_gravity():
    physics = Physics()
    kin = ArenaKinematics(physics.model, physics.cfg)
    planner, s = ArmPlanner(kin), _strike(kin)
    kin.update_gravity(True)
    with_gravity = planner.plan_strike(0, kin.ready_q, np.zeros(7), now=0.0, **s)
    kin.update_gravity(False)
    hits = planner._strikes.hits
    without = planner.plan_strike(0, kin.ready_q, np.zeros(7), now=0.0, **s)
    assert planner._strikes.hits == hits  # Not the plan checked against gravity's torques.
    assert _same_plan(
        without, ArmPlanner(kin).plan_strike(0, kin.ready_q, np.zeros(7), now=0.0, **s)
    )
    kin.update_gravity(True)
    assert _same_plan(with_gravity, planner.plan_strike(0, kin.ready_q, np.zeros(7), now=0.0, **s))
    assert planner._strikes.hits == hits + 1


def _frame_calls(kin, robot, face, normal, seeds, cfg) -> tuple[int, np.ndarray]:
    """Forward-kinematics passes of one `compute_pose_ik` call, and its position errors."""
    from control.arm.ik import compute_pose_ik

    calls = []
    frame = kin.compute_paddle_frame
    kin.compute_paddle_frame = lambda r, q: calls.append(1) or frame(r, q)
    try:
        _, pos_err, _ = compute_pose_ik(kin, robot, face, normal, seeds, q_ref=kin.ready_q,
                                        cfg=cfg)  # fmt: skip
    finally:
        del kin.compute_paddle_frame
    return len(calls), pos_err


def test_inverse_kinematics_ends_a_seed_that_stops_improving(setup):
    from control.arm.ik import IkConfig

    _, kin, _ = setup
    pos, rot = kin.compute_paddle_transform(0, kin.ready_q)
    near = (np.array([pos + 0.05 * rot[:, 0]]), np.array([rot[:, 2]]), np.array([kin.ready_q]))
    far_pos = kin.shoulders[0] + np.array([3.0, 0.0, 0.0])  # Far out of reach.
    far = (np.array([far_pos]), np.array([rot[:, 2]]), np.array([kin.ready_q]))
    never = dict(stall_after=1000, near_pos=0.0, near_angle=0.0)  # No stall rule.
    # Near: tolerances it does not reach (the damping and the secondary objective hold it a
    # little off); the seed stops improving close to the target and is done.
    tight = dict(pos_tolerance=1e-7, angle_tolerance=1e-7)
    n_stall, err = _frame_calls(kin, 0, *near, IkConfig(**tight))
    n_plain, err_plain = _frame_calls(kin, 0, *near, IkConfig(**tight, **never))
    assert 1e-7 < err[0] < 1e-4 and abs(err[0] - err_plain[0]) < 1e-5
    assert n_plain == IkConfig().give_up and n_stall < n_plain - 5
    # Far out of reach: never counted as converged, given up by `give_up` at the latest.
    n_stall, err = _frame_calls(kin, 0, *far, IkConfig())
    n_plain, _ = _frame_calls(kin, 0, *far, IkConfig(**never))
    assert err[0] > 1.0 and n_stall <= n_plain == IkConfig().give_up


def test_inverse_kinematics_does_not_give_up_a_seed_turning_its_paddle_over(setup):
    from control.arm.ik import IkConfig

    _, kin, _ = setup
    pos, rot = kin.compute_paddle_transform(0, kin.ready_q)
    rng = np.random.default_rng(1)
    for _ in range(10):  # The tenth of these: the face turned nearly over, 5 cm away.
        normal = -rot[:, 2] + rng.normal(0.0, 0.3, 3)
        face = pos + rng.normal(0.0, 0.05, 3)
    normal /= np.linalg.norm(normal)
    case = (np.array([face]), np.array([normal]), np.array([kin.ready_q]))
    _, err = _frame_calls(kin, 0, *case, IkConfig())
    assert err[0] < 1e-3  # Reached (within the planner's 2 mm).
    # Its error shrinks slowly while it turns: counted as stalled whatever it moved, it is lost.
    _, err = _frame_calls(kin, 0, *case, IkConfig(stall_step=math.inf))
    assert err[0] > 0.05


def test_the_back_face_is_solved_only_when_the_front_face_cannot_make_the_strike(setup):
    _, kin, _ = setup
    s = _strike(kin)
    planner, solved = ArmPlanner(kin), []
    compute = planner._compute_poses
    planner._compute_poses = lambda *a: solved.append(a[-1]) or compute(*a)
    plan = planner.plan_strike(0, kin.ready_q, np.zeros(7), now=0.0, **s)
    assert isinstance(plan, JointPlan) and solved == [1.0]  # The front face did it alone.
    q_hit = plan.sample(s["t_hit"])[0]
    _, normal = _face(kin, 0, q_hit, s["normal"], planner.cfg.paddle_thickness)
    assert kin.compute_paddle_transform(0, q_hit)[1][:, 2] @ normal > 0.99  # The front face.
    # The same strike with the front face made impossible: the back face is solved next.
    planner, solved = ArmPlanner(kin), []

    def front_fails(robot, face_pos, normal, q0, side):
        solved.append(side)
        return [] if side > 0 else compute(robot, face_pos, normal, q0, side)

    planner._compute_poses = front_fails
    plan = planner.plan_strike(0, kin.ready_q, np.zeros(7), now=0.0, **s)
    assert solved == [1.0, -1.0]
    # Here the back face cannot make it either (its pose turns the wrist too far in 0.5 s).
    assert isinstance(plan, PlanFailure) and "joint 7" in plan.reason
