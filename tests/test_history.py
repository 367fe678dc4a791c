"""The keyframe history: lookup by time, bounded horizon, truncation."""

from __future__ import annotations

import pytest

from sim.history import History, Keyframe


def _frame(tick: int, dt: float = 0.001) -> Keyframe:
    return Keyframe(tick=tick, time=tick * dt, payload=tick, nbytes=100)


def test_history_finds_the_latest_keyframe_at_or_before_a_time():
    history = History(interval=0.1)
    for tick in range(0, 1001, 100):
        history.update(_frame(tick))
    assert history.find(0.55).tick == 500
    assert history.find(0.5).tick == 500
    assert history.find(1.0).tick == 1000
    assert history.find(0.0).tick == 0


def test_history_drops_keyframes_older_than_its_horizon_and_counts_bytes():
    history = History(horizon=1.0, interval=0.1)
    for tick in range(0, 5001, 100):
        history.update(_frame(tick))
    assert history.span == pytest.approx((4.0, 5.0))
    assert len(history) == 11 and history.nbytes == 1100


def test_history_rejects_a_time_outside_what_it_holds():
    history = History(horizon=1.0, interval=0.1)
    for tick in range(0, 3001, 100):
        history.update(_frame(tick))
    with pytest.raises(ValueError, match=r"outside the recorded history \[2.000, 3.000\]"):
        history.find(1.5)
    with pytest.raises(ValueError, match="outside"):
        history.find(5.0)


def test_history_truncation_forgets_the_future_of_a_branch():
    history = History()
    for tick in range(0, 1001, 100):
        history.update(_frame(tick))
    history.truncate_after(450)
    assert history.span == pytest.approx((0.0, 0.4)) and history.nbytes == 500
    history.update(_frame(460))
    assert history.find(0.47).tick == 460


def test_history_refuses_a_keyframe_out_of_order():
    history = History()
    history.update(_frame(10))
    with pytest.raises(ValueError, match="not after"):
        history.update(_frame(10))


def test_history_says_when_a_keyframe_is_due():
    history = History(interval=0.1)
    assert history.due(0.0)
    history.update(_frame(0))
    assert not history.due(0.05) and history.due(0.1)
