"""Flight prediction against MuJoCo free flight (with net bounces), and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from control.ball.flight import (
    build_flight_config,
    compute_flight,
    compute_near_set,
    is_near_point,
)
from control.ball.impact import identify_impact_model
from control.ball.net_replay import ContactReplay
from sim import ArenaConfig, ContactKind, Physics
from sim.arena import NET_SURFACE

CFG = ArenaConfig()
H, R = CFG.net.height, CFG.ball.radius


@pytest.fixture(scope="module")
def replays() -> dict[bool, ContactReplay]:
    return {on: ContactReplay(CFG, gravity_on=on) for on in (True, False)}


def _cases(gravity_on: bool, n: int, seed: int):
    """Balls onto the net that stay clear of the arms and the ground for 1 s."""
    rng = np.random.default_rng(seed)
    for _ in range(n):
        if gravity_on:
            pos = np.r_[rng.uniform(-0.15, 0.15, 2), rng.uniform(1.0, 1.6)]
            vel = np.r_[rng.uniform(-0.3, 0.3, 2), rng.uniform(-2.0, 0.5)]
        else:
            d = np.r_[rng.uniform(-0.4, 0.4, 2), 1.0]
            vel = -rng.uniform(1.0, 6.0) * d / np.linalg.norm(d)
            pos = np.r_[rng.uniform(-0.3, 0.3, 2), H + R] - vel * rng.uniform(0.05, 0.3)
        yield pos, vel


def _simulate(physics: Physics, pos, vel, seconds: float = 1.0):
    physics.set_ball(pos, vel)
    result = physics.step(round(seconds / physics.model.opt.timestep))
    return physics.ball_pos(), result.events


# Measured over ~900 seeded drops each (fresh arena per 6): at most 3.6e-13 m after one net bounce,
# 5.9e-9 m after two (gravity on: the slow second bounce amplifies rounding); 6.2e-13 m without
# gravity. The replay steps MuJoCo itself; only the closed-form flight between contacts rounds.
@pytest.mark.parametrize(("gravity_on", "tolerance"), [(True, 1e-8), (False, 1e-11)])
def test_prediction_with_net_bounce_matches_mujoco_at_1s(physics, replays, gravity_on, tolerance):
    """Error at 1 s: under 1e-8 m (1e-5 mm) with gravity, 1e-11 m (1e-8 mm) without [m]."""
    physics.set_gravity(gravity_on)
    flight = build_flight_config(CFG, gravity_on=gravity_on)
    for pos, vel in _cases(gravity_on, 6, seed=1):
        t0 = physics.time
        path = compute_flight(pos, vel, cfg=flight, t0=t0, horizon=1.0, replay=replays[gravity_on])
        real, events = _simulate(physics, pos, vel)
        assert {e.kind for e in events} == {ContactKind.NET}
        begins = [e for e in events if e.begin]
        assert [c.kind for c in path.contacts] == [ContactKind.NET] * len(begins)
        # Each contact where MuJoCo found it; the first one when (its free flight leads there).
        for c, e in zip(path.contacts, begins, strict=True):
            assert np.linalg.norm(np.subtract(c.pos, e.pos)) <= tolerance
        first = path.contacts[0]
        assert np.linalg.norm(path.arcs[0].position(first.time) - first.pos) < 1e-9
        assert np.linalg.norm(path.position(t0 + 1.0) - real) <= tolerance


def test_free_flight_prediction_is_exact_on_the_physics_grid(physics):
    """Semi-implicit Euler lies on the parabola of velocity v + g dt/2 at every step."""
    flight = build_flight_config(CFG)
    pos, vel = np.array([2.5, 0.0, 3.0]), np.array([1.0, 0.5, 4.0])
    path = compute_flight(pos, vel, cfg=flight, horizon=0.8)
    assert path.contacts == () and path.end == "horizon"
    real, _ = _simulate(physics, pos, vel, 0.8)
    assert np.linalg.norm(path.position(0.8) - real) < 1e-9
    continuous = pos + vel * 0.8 + 0.5 * flight.g_vec * 0.8**2
    assert np.linalg.norm(continuous - real) > 1e-3  # The correction matters.


def test_closed_form_net_model_predicts_the_bounce_within_a_few_centimetres(physics):
    net = identify_impact_model(physics.model, NET_SURFACE)
    flight = build_flight_config(CFG)
    errors = []
    for pos, vel in _cases(True, 6, seed=2):
        path = compute_flight(pos, vel, cfg=flight, t0=physics.time, horizon=1.0, net=net)
        t0 = physics.time
        real, _ = _simulate(physics, pos, vel)
        assert path.contacts[0].kind is ContactKind.NET
        errors.append(np.linalg.norm(path.position(t0 + 1.0) - real))
    assert max(errors) < 0.1


def test_identified_net_restitution_is_near_the_configured_one(mj_model):
    net = identify_impact_model(mj_model, NET_SURFACE)
    assert net.restitution == pytest.approx(CFG.net.restitution, abs=0.03)
    assert 0.005 < net.duration < 0.03
    assert 0.5 < net.tangential <= 1.0


def test_impact_identification_takes_gravity_from_the_model_or_the_caller(physics, mj_model):
    on = identify_impact_model(mj_model, NET_SURFACE)
    physics.set_gravity(False)
    with pytest.raises(ValueError, match="gravity"):
        identify_impact_model(physics.model, NET_SURFACE)
    assert identify_impact_model(physics.model, NET_SURFACE, gravity=CFG.gravity) == on


def test_path_reports_the_rim_when_there_is_no_replay():
    flight = build_flight_config(CFG)
    # Straight down onto the rim line.
    path = compute_flight((CFG.net.radius, 0.0, 0.8), (0.0, 0.0, -1.0), cfg=flight, horizon=1.0)
    assert path.end == "rim"


def test_replayed_path_bounces_off_the_rim(replays):
    flight = build_flight_config(CFG)
    path = compute_flight(
        (CFG.net.radius, 0.0, 0.8), (0.0, 0.0, -1.0), cfg=flight, horizon=1.0, replay=replays[True]
    )
    assert ContactKind.RIM in [c.kind for c in path.contacts]


@pytest.mark.parametrize(
    ("pos", "vel"),
    [
        ((math.nan, 0.0, 1.0), (0.0, 0.0, 0.0)),
        ((0.0, 0.0, 1.0), (math.inf, 0.0, 0.0)),
        ((0.0, 1.0), (0, 0, 0)),
    ],
)
def test_non_finite_or_malformed_state_gives_an_invalid_path_not_an_exception(pos, vel):
    path = compute_flight(pos, vel, cfg=build_flight_config(CFG))
    assert not path.ok and path.end == "invalid" and path.reason


def test_path_samples_are_in_time_order_and_cover_the_horizon(replays):
    path = compute_flight(
        (0.1, 0.0, 1.2),
        (0.2, 0.0, 0.0),
        cfg=build_flight_config(CFG),
        horizon=1.0,
        replay=replays[True],
    )
    times, positions = path.sample(0.01)
    assert np.all(np.diff(times) > 0) and times[-1] == pytest.approx(1.0, abs=0.011)
    assert positions.shape == (times.size, 3)
    assert min(p[2] for p in positions) > H  # It bounced rather than passing through the net.


def test_the_one_point_near_test_answers_as_the_array_one():
    cfg = build_flight_config(ArenaConfig())
    rng = np.random.default_rng(7)
    # Around the net, rim, legs and ground, where the answers change.
    pts = np.column_stack([rng.uniform(-0.7, 0.7, 20000), rng.uniform(-0.7, 0.7, 20000),
                           rng.uniform(-0.05, 0.5, 20000)])  # fmt: skip
    near = compute_near_set(cfg, pts)
    assert 0.1 < near.mean() < 0.9
    assert [is_near_point(cfg, p) for p in pts] == near.tolist()
