"""State frames: a frozen, copied picture of the match that agrees with the physics and rules."""

from __future__ import annotations

import json

import numpy as np
import pytest

from server.match import Match, MatchConfig


@pytest.fixture(scope="module")
def match() -> Match:
    match = Match(MatchConfig(seed=7))
    while match.time < 2.0:
        match.tick()
    return match


def test_frame_matches_the_physics_and_the_referee(match):
    frame = match.frame()
    physics = match.physics
    ball = frame.body_names.index("ball")
    assert frame.time == match.time and frame.tick == match.tick_count
    # Poses are those of the current state: the ball's body is where its free joint says.
    assert np.array_equal(frame.ball_pos, physics.ball_pos())
    assert np.allclose(frame.body_pos[ball], physics.ball_pos(), atol=1e-12, rtol=0)
    paddle = frame.body_names.index("robot0/paddle")
    assert physics.model.site("robot0/paddle_face").bodyid[0] == paddle + 1  # No world body.
    assert np.array_equal(frame.ball_vel, physics.ball_vel())
    assert frame.body_pos.shape == (physics.model.nbody - 1, 3)
    assert frame.phase == match.referee.phase.value and frame.score == match.referee.score
    assert (frame.server, frame.receiver) == (match.referee.server, match.referee.receiver)
    assert frame.params == match.params
    assert frame.history_span[0] == 0.0 and frame.history_span[1] == match.time


def test_frame_is_a_copy_that_cannot_be_written_and_does_not_follow_the_match(match):
    frame = match.frame()
    with pytest.raises(ValueError):
        frame.body_pos[0, 0] = 1.0
    before = frame.ball_pos.copy()
    match.tick()
    assert np.array_equal(frame.ball_pos, before)
    assert not np.array_equal(match.frame().body_pos, frame.body_pos)


def test_frame_json_form_has_every_body_and_the_game_state(match):
    data = json.loads(json.dumps(match.frame().to_dict()))
    assert {"ball", "robot0/paddle", "robot3/panda_link7"} <= set(data["bodies"])
    assert len(data["bodies"]["ball"]["wxyz"]) == 4
    assert data["possession"] in ("red", "blue") and data["params"]["gravity"] is True


def test_publish_hook_gets_a_frame_every_tick_and_its_failure_never_stops_the_loop():
    got = []

    def publish(frame, events):
        got.append((frame.tick, [e.type for e in events]))
        if len(got) == 3:
            raise RuntimeError("subscriber went away")

    match = Match(MatchConfig(seed=1), publish=publish)
    for _ in range(700):
        match.tick()
    assert [tick for tick, _ in got] == list(range(1, 701))
    assert any("serve" in types for _, types in got)


def test_publishing_frames_does_not_change_the_game():
    quiet, watched = (
        Match(MatchConfig(seed=1)),
        Match(MatchConfig(seed=1), publish=lambda f, e: None),
    )
    for _ in range(3000):
        quiet.tick()
        watched.tick()
    assert quiet.events == watched.events
    assert np.array_equal(quiet.snapshot().physics.state, watched.snapshot().physics.state)
