"""Contact classification in small placed-ball scenes of the real arena."""

from __future__ import annotations

import numpy as np
import pytest

from sim import ContactKind, Physics, paddle_site_name
from sim.arena import rim_geom_name
from sim.contacts import build_geom_table


def _events_after(physics: Physics, pos, vel=(0.0, 0.0, 0.0), steps: int = 200):
    physics.set_ball(pos, vel)
    events = []
    for _ in range(steps):
        events.extend(physics.step(1).events)
    return events


def _first_begin(events):
    begins = [e for e in events if e.begin]
    assert begins, "the ball touched nothing"
    return begins[0]


def test_ball_dropped_on_net_centre_gives_a_net_event_then_its_end(physics):
    events = _events_after(physics, (0.1, -0.1, 0.203 + 0.0485 + 0.05))
    first = _first_begin(events)
    assert (first.kind, first.robot) == (ContactKind.NET, None)
    ends = [e for e in events if not e.begin]
    assert ends and ends[0].kind == ContactKind.NET and ends[0].time > first.time


def test_ball_dropped_on_the_rim_gives_a_rim_event(physics):
    centre = physics.data.geom(rim_geom_name(3)).xpos
    first = _first_begin(_events_after(physics, centre + (0, 0, 0.0485 + 0.03)))
    assert first.kind == ContactKind.RIM


def test_ball_dropped_away_from_everything_gives_a_ground_event(physics):
    first = _first_begin(_events_after(physics, (0.0, 2.5, 0.2), steps=300))
    assert first.kind == ContactKind.GROUND
    assert first.time > 0.0


@pytest.mark.parametrize("robot", range(4))
def test_ball_pushed_onto_a_paddle_is_credited_to_that_robot(physics, robot):
    site = physics.data.site(paddle_site_name(robot))
    normal = site.xmat.reshape(3, 3)[:, 2]
    start = site.xpos + normal * (0.0485 + 0.03)
    physics.set_gravity(False)
    first = _first_begin(_events_after(physics, start, vel=-1.0 * normal, steps=100))
    assert (first.kind, first.robot) == (ContactKind.PADDLE, robot)


@pytest.mark.parametrize("robot", range(4))
def test_ball_on_a_link_is_a_robot_body_contact_of_that_robot(physics, robot):
    link = physics.data.body(f"robot{robot}/panda_link4").xpos
    physics.set_gravity(False)
    first = _first_begin(_events_after(physics, link + (0, 0, 0.15), vel=(0, 0, -1.0), steps=200))
    assert (first.kind, first.robot) == (ContactKind.ROBOT, robot)


def test_event_time_and_position_are_those_of_the_touching_substep(physics):
    physics.set_gravity(False)
    z0 = 0.203 + 0.0485 + 0.02
    events = _events_after(physics, (0.0, 0.0, z0), vel=(0, 0, -1.0), steps=100)
    first = _first_begin(events)
    # Constant 1 m/s from 2 cm above: contact at about 20 ms, ball centre at the surface.
    assert first.time == pytest.approx(0.02, abs=0.0015)
    assert first.pos[2] == pytest.approx(0.203 + 0.0485, abs=0.002)


def test_event_carries_the_time_of_the_state_whose_ball_position_it_reports(physics):
    """Contacts are found before integration: the event's time and position are one state's."""
    physics.set_gravity(False)
    physics.set_ball((0.0, 0.0, 0.203 + 0.0485 + 0.0203), vel=(0, 0, -1.0))
    seen = []
    for _ in range(100):
        before = (physics.time, tuple(float(x) for x in physics.ball_pos()))
        for event in physics.step(1).events:
            seen.append(event)
            assert (event.time, event.pos) == before
    assert seen and seen[0].begin


def test_every_geom_except_the_ball_is_classified(physics):
    kinds, robots = build_geom_table(physics.model)
    assert (kinds == 0).sum() == 1
    for robot in range(4):
        assert (robots == robot).sum() >= 8
    assert {int(k) for k in kinds} == {0, *map(int, ContactKind)}
    assert np.count_nonzero(kinds == ContactKind.PADDLE) == 4
