"""Aim points on the net: feeding an opponent, never a rebound back onto the set."""

from __future__ import annotations

import numpy as np
import pytest

from control.ball import build_flight_config, build_hitting_zones, identify_impact_model
from control.ball.aim import compute_feed_target, compute_spike_target
from control.ball.mirror import compute_launch_velocity
from control.ball.rebound import (
    compute_clearances,
    compute_falls_back,
    compute_feed_score,
    compute_feed_scores,
    compute_rebound_clearance,
    compute_rebounds,
)
from sim import ArenaConfig
from sim.arena import NET_SURFACE

HIT = np.array([0.62, 0.62, 0.6])  # In front of robot 0.


@pytest.fixture(scope="module")
def world(mj_model):
    cfg = ArenaConfig()
    return (
        build_flight_config(cfg),
        identify_impact_model(mj_model, NET_SURFACE),
        build_hitting_zones(cfg.bases),
    )


def _landing_velocity(target, flight, T):
    return compute_launch_velocity(HIT, target, T, flight.g_vec) + flight.g_vec * T


def test_feed_target_sends_the_rebound_through_the_chosen_zone(world):
    flight, net, zones = world
    target, score = compute_feed_target(
        HIT, zone=zones[1], flight_time=0.4, net=net, flight=flight,
        rng=np.random.default_rng(0), aim_noise=0.0,
    )  # fmt: skip
    assert np.hypot(*target[:2]) < flight.surface_radius - flight.ball_radius
    centre = np.array([0.0, 0.0, target[2]])
    centre_score = compute_feed_score(
        centre, _landing_velocity(centre, flight, 0.4), zones[1], net, flight
    )
    assert (
        np.isfinite(score) and score >= centre_score
    )  # The best of the candidates (centre included).
    # Its rebound fits robot 1's zone better than robot 2's (the other opponent).
    v = _landing_velocity(target, flight, 0.4)
    assert compute_feed_score(target, v, zones[1], net, flight) > compute_feed_score(
        target, v, zones[2], net, flight
    )


def test_a_slow_drop_at_the_net_centre_falls_back_onto_the_set(world):
    flight, net, _ = world
    centre = np.array([0.0, 0.0, flight.net_height + flight.ball_radius])
    assert compute_falls_back(centre, np.array([0.0, 0.0, -2.0]), net, flight)
    assert not compute_falls_back(centre, np.array([3.0, 0.0, -3.0]), net, flight)


@pytest.mark.parametrize("seed", range(5))
def test_kill_spikes_never_aim_at_a_rebound_back_onto_the_set(world, seed):
    flight, net, zones = world
    T = 0.4
    target = compute_spike_target(
        HIT, opponents=[zones[1], zones[2]], net=net, flight=flight, rng=np.random.default_rng(seed),
        flight_time=T, aim_noise=0.02,
    )  # fmt: skip
    assert not compute_falls_back(target, _landing_velocity(target, flight, T), net, flight)


def test_rebounds_of_many_landings_score_as_each_alone(world):
    flight, net, zones = world
    rng = np.random.default_rng(3)
    pos = np.column_stack([rng.uniform(-0.4, 0.4, (40, 2)), np.full(40, 0.35)])
    vel = np.column_stack([rng.uniform(-3, 3, (40, 2)), rng.uniform(-6, -0.5, 40)])
    rebounds = compute_rebounds(pos, vel, net, flight)
    assert rebounds.falls_back.any() and not rebounds.falls_back.all()
    scores = compute_feed_scores(rebounds, zones[1])
    clearances = compute_clearances(rebounds, zones[1:3])
    for k in range(40):
        assert scores[k] == compute_feed_score(pos[k], vel[k], zones[1], net, flight)
        assert clearances[k] == compute_rebound_clearance(pos[k], vel[k], zones[1:3], net, flight)
        assert rebounds.falls_back[k] == compute_falls_back(pos[k], vel[k], net, flight)
