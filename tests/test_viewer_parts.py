"""The viewer's parts that need no browser: the predicted path it draws, the following camera,
the alive keys it reads, its stream figures and its export buffer."""

from __future__ import annotations

import numpy as np
import pytest

from server.viewer.camera import compute_follow_pose
from server.viewer.matches import match_id_of
from server.viewer.overlay import GRAVITY, NetDisk, compute_predicted_path
from server.viewer.recorder import Recorder
from server.viewer.stats import StreamStats


def test_the_predicted_path_is_one_arc_when_it_reaches_the_planned_contact():
    pos, vel = np.array([1.0, 0.5, 0.8]), np.array([-1.0, 0.0, 2.0])
    t = 0.6
    contact = pos + vel * t + 0.5 * GRAVITY * t * t
    path = compute_predicted_path(pos, vel, GRAVITY, t, contact, NetDisk())
    assert np.allclose(path[0], pos) and np.allclose(path[-1], contact)
    assert np.allclose(path[len(path) // 2], pos + vel * t / 2 + GRAVITY * (t / 2) ** 2 / 2,
                       atol=0.02)  # fmt: skip


def test_the_predicted_path_bounces_on_the_net_and_ends_at_the_planned_contact():
    net = NetDisk()
    pos, vel = np.array([0.6, 0.0, 1.0]), np.array([-1.0, 0.0, 0.0])  # Comes down onto the net.
    contact = np.array([-0.9, 0.0, 0.9])  # On the other side, after a bounce.
    path = compute_predicted_path(pos, vel, GRAVITY, 0.9, contact, net)
    assert np.allclose(path[-1], contact, atol=1e-9)
    lowest = path[np.argmin(path[:, 2])]
    assert lowest[2] == pytest.approx(net.centre[2] + net.ball_radius, abs=0.02)
    assert np.hypot(lowest[0], lowest[1]) < net.radius


def test_the_following_camera_eases_toward_the_ball_and_keeps_its_offset():
    pose = compute_follow_pose(np.zeros(3), np.array([1.0, 0.0, 1.0]))
    look = np.array(pose.look_at)
    assert 0.0 < look[0] < 1.0 and 0.0 < look[2] < 1.0
    assert np.allclose(np.array(pose.position) - look, [1.6, -1.6, 1.1])


def test_alive_keys_give_their_match_id_and_other_keys_none():
    assert match_id_of("spikeball/court-2/alive") == "court-2"
    assert match_id_of("spikeball/court-2/state") is None
    assert match_id_of("other/court-2/alive") is None


def test_stream_figures_count_updates_and_delays():
    stats = StreamStats(window=1e9)
    now = 1e9
    for k in range(61):
        stats.add(now + k / 60 - 0.004, now + k / 60)
    rate, median, p95 = stats.compute()
    assert rate == pytest.approx(60.0, rel=1e-6)
    assert median == pytest.approx(4.0, abs=1e-3) and p95 == pytest.approx(4.0, abs=1e-3)


def test_the_export_buffer_keeps_the_last_seconds_and_starts_over_after_a_seek_back():
    recorder = Recorder(seconds=2.0, rate=10.0)
    poses = np.zeros((3, 7))
    for k in range(100):
        recorder.add(k * 0.05, poses)
    first, last = recorder.span
    assert last == pytest.approx(4.95) and 1.8 < last - first <= 2.0
    recorder.add(1.0, poses)  # A seek went back: the buffer starts again from there.
    assert recorder.span == (1.0, 1.0)
    with pytest.raises(ValueError, match="export_seconds"):
        Recorder(seconds=0.5)
