"""Strike math (launch velocity, mirror law), strike planning, targets, and kinematic-paddle strikes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from control.ball.aim import TargetConfig, compute_pass_target, compute_spike_target
from control.ball.flight import build_flight_config, compute_flight
from control.ball.impact import ImpactModel, identify_impact_model
from control.ball.intercept import ArmTiming, build_hitting_zones
from control.ball.mirror import (
    compute_face_wxyz,
    compute_launch_velocity,
    compute_min_speed_time,
    compute_mirror_law,
)
from control.ball.net_replay import ContactReplay
from control.ball.rebound import compute_rebound_clearance
from control.ball.strike import NoStrike, StrikeState, compute_strike
from server.bench.strike import measure_strikes
from sim import ArenaConfig
from sim.arena import NET_SURFACE, paddle_geom_name

CFG = ArenaConfig()
FLIGHT = build_flight_config(CFG)
ZONES = build_hitting_zones(CFG.bases)
vectors = st.tuples(*[st.floats(-3.0, 3.0)] * 3).map(np.array)


@pytest.fixture(scope="module")
def paddle(mj_model) -> ImpactModel:
    return identify_impact_model(mj_model, paddle_geom_name(0))


@pytest.fixture(scope="module")
def replay() -> ContactReplay:
    return ContactReplay(CFG)


@settings(max_examples=50, deadline=None)
@given(vectors, vectors, st.floats(0.05, 2.0))
def test_launch_velocity_lands_on_the_target_under_ballistic_integration(start, target, T):
    v = compute_launch_velocity(start, target, T, FLIGHT.g_vec)
    # Semi-implicit Euler at a fine step converges to the exact parabola.
    n = 20000
    dt = T / n
    p, vel = start.astype(float), v.astype(float)
    for _ in range(n):
        vel = vel + FLIGHT.g_vec * dt
        p = p + vel * dt
    assert np.linalg.norm(p - target) < 1e-3 * (1 + T)


@settings(max_examples=50, deadline=None)
@given(st.tuples(*[st.floats(-3.0, 3.0)] * 2, st.floats(-2.0, 2.0)).map(np.array))
def test_min_speed_time_minimises_the_launch_speed(dp):
    assume(np.linalg.norm(dp) > 0.05)
    T = compute_min_speed_time(np.zeros(3), dp, FLIGHT.gravity)
    speed = np.linalg.norm(compute_launch_velocity(np.zeros(3), dp, T, FLIGHT.g_vec))
    for factor in (0.9, 1.1):
        other = np.linalg.norm(compute_launch_velocity(np.zeros(3), dp, T * factor, FLIGHT.g_vec))
        assert speed <= other + 1e-12
    assert speed**2 == pytest.approx(FLIGHT.gravity * (np.linalg.norm(dp) + dp[2]), rel=1e-9)


@settings(max_examples=100, deadline=None)
@given(vectors, vectors, st.floats(0.3, 1.0), st.floats(0.5, 1.0))
def test_mirror_law_reproduces_v_out_under_the_reflection_model(v_in, v_out, e, c_t):
    assume(np.linalg.norm(v_out - c_t * v_in) > 1e-3)
    n, s = compute_mirror_law(v_in, v_out, e, c_t)
    model = ImpactModel(restitution=e, tangential=c_t, duration=0.0, ball_radius=CFG.ball.radius)
    v_p = s * n
    result = v_p + model.compute_exit_velocity(v_in - v_p, n)
    assert np.allclose(result, v_out, atol=1e-9)


def test_frictionless_mirror_law_is_the_issue_formula():
    v_in, v_out, e = np.array([1.0, -2.0, -1.0]), np.array([-3.0, 1.0, 0.5]), 0.8
    n, s = compute_mirror_law(v_in, v_out, e)
    assert np.allclose(n, (v_out - v_in) / np.linalg.norm(v_out - v_in))
    assert s == pytest.approx((v_out @ n + e * (v_in @ n)) / (1 + e))


def test_a_paddle_that_gives_way_is_moved_faster_by_that_share_of_the_ball_change():
    v_in, v_out, e = np.array([1.0, -2.0, -1.0]), np.array([-3.0, 1.0, 0.5]), 0.8
    n, s = compute_mirror_law(v_in, v_out, e)
    n_give, s_give = compute_mirror_law(v_in, v_out, e, give=0.01)
    assert np.allclose(n_give, n)  # The face turns the same way.
    # The ball's normal velocity change is |v_out - v_in| here (n is along it).
    assert s_give - s == pytest.approx(0.01 * np.linalg.norm(v_out - v_in))


@settings(max_examples=50, deadline=None)
@given(vectors, st.tuples(*[st.floats(-1, 1)] * 4))
def test_face_orientation_has_its_z_axis_along_the_normal(n, ref):
    assume(np.linalg.norm(n) > 1e-2 and np.linalg.norm(ref) > 1e-2)
    n = n / np.linalg.norm(n)
    w, x, y, z = compute_face_wxyz(n, tuple(np.asarray(ref) / np.linalg.norm(ref)))
    z_axis = np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])
    assert np.allclose(z_axis, n, atol=1e-9)


def _incoming_path(replay, robot: int = 0, factor: float = 1.0):
    c = np.asarray(CFG.bases[robot])
    aim = np.r_[c * (1 - 0.55 / np.linalg.norm(c)), 0.6]
    start = np.array([0.0, 0.0, CFG.net.height + CFG.ball.radius + 0.02])
    T = 0.45 / factor
    vel = (aim - start) / T - 0.5 * FLIGHT.g_vec * T
    return compute_flight(start, vel, cfg=FLIGHT, horizon=1.5, replay=replay)


def test_spike_strike_state_is_consistent_and_within_limits(replay, paddle):
    path = _incoming_path(replay)
    target = np.array([0.1, -0.1, CFG.net.height + CFG.ball.radius])
    plan = compute_strike(
        path,
        robot=0,
        zone=ZONES[0],
        target=target,
        flight_time=0.3,
        now=0.0,
        paddle=paddle,
        flight=FLIGHT,
    )
    assert isinstance(plan, StrikeState)
    assert np.linalg.norm(plan.normal) == pytest.approx(1.0)
    assert np.allclose(plan.ball_pos, plan.face_pos + CFG.ball.radius * plan.normal)
    assert np.allclose(plan.paddle_vel, plan.paddle_speed * plan.normal)
    assert abs(plan.paddle_speed) <= 2.0
    assert (plan.ball_vel_in - plan.paddle_vel) @ plan.normal < 0  # The ball approaches the face.
    # The touch is scheduled half a step before a physics step.
    assert (plan.t_hit / CFG.timestep) % 1.0 == pytest.approx(0.5, abs=1e-6)


def test_target_beyond_the_rim_is_rejected_or_replaced_by_a_clear_shot(replay, paddle):
    path = _incoming_path(replay)
    # Behind the far rim, low: the direct line passes through the rim.
    target = np.array([-0.6, -0.6, CFG.net.height])
    plan = compute_strike(
        path,
        robot=0,
        zone=ZONES[0],
        target=target,
        flight_time=0.15,
        now=0.0,
        paddle=paddle,
        flight=FLIGHT,
    )
    if isinstance(plan, StrikeState):
        assert plan.flight_time != pytest.approx(0.15)  # Fell back to another flight time.
    else:
        assert plan.reason


@pytest.mark.parametrize(
    ("target", "reason_part"),
    [((math.nan, 0.0, 0.3), "finite"), ((30.0, 30.0, 0.3), "paddle speed"), ((0.0, 0.0), "three")],
)
def test_bad_or_unreachable_target_gives_no_strike_with_a_reason(
    replay, paddle, target, reason_part
):
    path = _incoming_path(replay)
    plan = compute_strike(
        path,
        robot=0,
        zone=ZONES[0],
        target=target,
        flight_time=0.3,
        now=0.0,
        paddle=paddle,
        flight=FLIGHT,
    )
    assert isinstance(plan, NoStrike) and reason_part in plan.reason


def test_non_finite_ball_gives_no_strike(paddle):
    path = compute_flight((math.nan, 0, 1), (0, 0, 0), cfg=FLIGHT)
    plan = compute_strike(
        path,
        robot=0,
        zone=ZONES[0],
        target=(0, 0, 0.25),
        flight_time=0.3,
        now=0.0,
        paddle=paddle,
        flight=FLIGHT,
    )
    assert isinstance(plan, NoStrike) and "not finite" in plan.reason


def test_ball_that_never_reaches_the_zone_gives_no_strike(replay, paddle):
    path = _incoming_path(replay, robot=2)
    plan = compute_strike(
        path,
        robot=0,
        zone=ZONES[0],
        target=(0, 0, 0.25),
        flight_time=0.3,
        now=0.0,
        paddle=paddle,
        flight=FLIGHT,
    )
    assert isinstance(plan, NoStrike) and "never enters" in plan.reason


def test_spike_target_is_inside_the_rim_and_reproducible_with_a_seed(mj_model):
    net = identify_impact_model(mj_model, NET_SURFACE)
    opponents = [ZONES[1], ZONES[2]]
    hit, T = np.array([0.6, 0.6, 0.6]), 0.4

    def spike(seed):
        return compute_spike_target(
            hit, opponents=opponents, net=net, flight=FLIGHT, rng=np.random.default_rng(seed),
            flight_time=T, aim_noise=0.02,
        )  # fmt: skip

    target = spike(3)
    assert np.array_equal(target, spike(3)) and not np.array_equal(target, spike(4))
    assert math.hypot(target[0], target[1]) <= FLIGHT.surface_radius - FLIGHT.ball_radius
    assert target[2] == pytest.approx(CFG.net.height + CFG.ball.radius)
    # The chosen point's rebound stays clearer of the opponents than a spike at the centre.
    centre = np.array([0.0, 0.0, target[2]])

    def clearance(p):
        v_land = compute_launch_velocity(hit, p, T, FLIGHT.g_vec) + FLIGHT.g_vec * T
        return compute_rebound_clearance(p, v_land, opponents, net, FLIGHT)

    assert clearance(target) > clearance(centre)
    assert clearance(target) > 0.0


def test_pass_target_is_above_the_partner_zone_and_gives_the_partner_time_to_reach_it():
    partner, timing, slack = ZONES[3], ArmTiming(latency=0.1, speed=1.0), TargetConfig().pass_slack
    preferred = 0.45

    def pass_to(paddle):
        return compute_pass_target(
            partner=partner, flight=FLIGHT, rng=np.random.default_rng(0), flight_time=preferred,
            aim_noise=0.02, partner_paddle=paddle, timing=timing,
        )  # fmt: skip

    target, T = pass_to(None)
    assert partner.contains(target, tol=0.05)
    assert T == preferred  # No paddle given: the preferred flight time.
    assert pass_to(target)[1] == preferred  # A paddle already there (0.2 s away): preferred too.
    far = target + np.array([0.0, 0.0, 1.5])  # 1.5 m above the target: 1.6 s to get there.
    target_far, T_far = pass_to(far)
    assert np.array_equal(target_far, target)
    assert T_far == pytest.approx(0.1 + 1.5 / 1.0 + slack)  # The partner's reach time binds.


def test_kinematic_paddle_sends_the_ball_to_its_target_within_5cm():
    """The planned strike state, realised by a kinematic paddle in MuJoCo (spikes and passes)."""
    res = measure_strikes(CFG, n=16, seed=7)
    assert res["planned"] == 16
    assert res["spike_max_m"] <= 0.05
    assert res["pass_max_m"] <= 0.05
