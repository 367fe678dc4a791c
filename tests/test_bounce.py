"""Restitution of the net, the paddle and the ground, measured by simulated drops in the arena."""

from __future__ import annotations

import math

import numpy as np
import pytest

from control.arm import JointPD
from server.bench.bounce import PADDLE_UP_Q
from sim import ContactKind, Physics, paddle_site_name
from sim.config import ArenaConfig, PaddleConfig
from sim.drop_test import measure_rebound
from sim.restitution import compute_restitution_solref, measure_restitution


def test_net_rebounds_a_ball_dropped_from_5_feet_about_20_inches(physics):
    """Official net tension: a ball dropped from 1.52 m (bottom of ball, above the ground)
    rebounds about 0.51 m above the net surface."""
    radius = physics.cfg.ball.radius
    peak = measure_rebound(physics, (0.0, 0.0, 1.524 + radius), ContactKind.NET)
    rebound = peak - radius - physics.cfg.net.height
    assert rebound == pytest.approx(0.508, abs=0.05)
    restitution = math.sqrt(rebound / (1.524 - physics.cfg.net.height))
    assert restitution == pytest.approx(0.62, abs=0.03)


_PADDLE_ON_ARM_RESTITUTION = 0.7727
"""Restitution measured by a 0.5 m drop onto robot 0's paddle held up by joint PD, for the
default `PaddleConfig.restitution` of 0.8 (the contact model alone gives 0.799): the arm gives
way a little under the impact. ``spikeball bench bounce`` prints the same figure. Measured
sensitivities: config 0.79 / 0.81 -> 0.764 / 0.785, paddle stiffness halved -> 0.763, joint PD
gains halved / doubled -> 0.770 / 0.779."""


def test_paddle_held_by_its_arm_rebounds_at_the_measured_restitution(physics):
    assert physics.cfg.paddle.restitution == 0.8  # The configuration the measurement is for.
    physics.set_arm_q(0, PADDLE_UP_Q)
    pd = JointPD(physics)
    pd.target[0] = PADDLE_UP_Q
    site = physics.data.site(paddle_site_name(0))
    assert site.xmat.reshape(3, 3)[2, 2] > math.cos(math.radians(3))
    face = site.xpos.copy()
    radius = physics.cfg.ball.radius
    drop = 0.5
    peak = measure_rebound(
        physics, face + (0, 0, radius + drop), ContactKind.PADDLE, control=pd.compute
    )
    face_now = physics.data.site(paddle_site_name(0)).xpos[2]
    restitution = math.sqrt((peak - radius - face_now) / drop)
    # +-0.002 is +-2.6 mm of the 0.30 m rebound; each change listed above leaves this band.
    assert restitution == pytest.approx(_PADDLE_ON_ARM_RESTITUTION, abs=0.002)


def test_paddle_restitution_follows_a_changed_config():
    cfg = ArenaConfig(paddle=PaddleConfig(restitution=0.5))
    solref = compute_restitution_solref(0.5, stiffness=cfg.paddle.stiffness, timestep=cfg.timestep)
    assert measure_restitution(solref, timestep=cfg.timestep) == pytest.approx(0.5, abs=0.01)
    physics = Physics(cfg)
    geom = physics.model.geom("robot0/paddle")
    np.testing.assert_allclose(geom.solref, solref)


def test_ground_is_soft_and_barely_bounces(physics):
    radius = physics.cfg.ball.radius
    physics.set_ball((2.0, 0.0, 1.0 + radius))
    landed, highest = False, 0.0
    for _ in range(1500):
        landed = landed or any(e.kind == ContactKind.GROUND for e in physics.step(1).events)
        if landed:
            highest = max(highest, physics.ball_pos()[2] - radius)
    assert landed
    assert highest < 0.02


@pytest.mark.parametrize("restitution", [0.1, 0.3, 0.62, 0.8, 1.0])
@pytest.mark.parametrize("stiffness", [5e4, 2e5])
def test_restitution_solref_reproduces_the_asked_restitution(restitution, stiffness):
    solref = compute_restitution_solref(restitution, stiffness=stiffness, timestep=0.001)
    assert solref[0] == -stiffness and solref[1] <= 0
    assert measure_restitution(solref, timestep=0.001) == pytest.approx(restitution, abs=0.01)


def test_restitution_solref_stays_stable_and_near_dead_for_zero():
    solref = compute_restitution_solref(0.0, stiffness=2e5, timestep=0.001)
    assert measure_restitution(solref, timestep=0.001) < 0.12
