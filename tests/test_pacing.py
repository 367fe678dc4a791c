"""Pacing against a (fake, deterministic) wall clock."""

from __future__ import annotations

import numpy as np
import pytest

from server.pacing import Pacer


class _Clock:
    def __init__(self) -> None:
        self.t = 100.0
        self.sleeps: list[float] = []

    def __call__(self) -> float:
        return self.t

    def sleep(self, dt: float) -> None:
        assert dt >= 0
        self.sleeps.append(dt)
        self.t += dt


def test_pacer_holds_the_requested_realtime_factor():
    clock = _Clock()
    pacer = Pacer(clock=clock, sleep=clock.sleep)
    for k in range(1001):
        pacer.update(k * 0.001, 2.0)
    assert clock.t - 100.0 == pytest.approx(0.5)


def test_pacer_sleeps_once_per_few_ticks_and_still_holds_real_time():
    clock = _Clock()
    pacer = Pacer(clock=clock, sleep=clock.sleep)
    sleeps = clock.sleeps
    for k in range(1001):  # 1 ms ticks that take no wall time, at real time.
        pacer.update(k * 0.001, 1.0)
    assert clock.t - 100.0 == pytest.approx(1.0, abs=0.002)  # Behind by less than 2 ms.
    assert 300 <= len(sleeps) <= 500  # Every second or third tick (not 1000 sleeps)...
    assert min(sleeps) >= 0.002 - 1e-9  # ... of 2 ms each.


def test_pacer_with_a_lead_sleeps_once_per_state_period_and_wakes_when_a_state_is_due():
    clock = _Clock()
    pacer = Pacer(clock=clock, sleep=clock.sleep)
    sleeps = clock.sleeps
    period, due, sent = 1 / 60, 100.0, []
    for k in range(1001):  # 1 ms ticks that take no wall time, at real time, as MatchService.
        pacer.update(k * 0.001, 1.0, min_sleep=period, wake_in=due - clock.t)
        if clock.t >= due:
            sent.append(clock.t)
            due += period
    assert clock.t - 100.0 == pytest.approx(1.0, abs=period)
    assert 55 <= len(sleeps) <= 65  # One sleep per state period, not one per few ticks...
    assert (
        len(sent) == 61 and max(t - d for t, d in zip(sent, 100.0 + period * np.arange(61))) < 1e-9
    )
    # ... and no later than the state due: the wake-up is the message's.


def test_pacer_factor_zero_never_sleeps():
    clock = _Clock()
    pacer = Pacer(clock=clock, sleep=clock.sleep)
    for k in range(1000):
        pacer.update(k * 0.001, 0.0)
    assert clock.t == 100.0


def test_pacer_restarts_its_reference_after_a_seek_back():
    clock = _Clock()
    pacer = Pacer(clock=clock, sleep=clock.sleep)
    for k in range(101):
        pacer.update(10 + k * 0.01, 1.0)
    start = clock.t
    pacer.update(2.0, 1.0)  # Rewound: no sleep, no catch-up.
    pacer.update(2.5, 1.0)
    assert clock.t - start == pytest.approx(0.5)


def test_pacer_counts_the_ticks_that_keep_the_match_within_its_lead():
    clock = _Clock()
    pacer = Pacer(clock=clock, sleep=clock.sleep)
    assert pacer.count_ticks(0.0, 1.0, tick=0.001, lead=0.016, at_most=50) == 1  # No reference.
    pacer.update(0.0, 1.0)
    assert pacer.count_ticks(0.0, 1.0, tick=0.001, lead=0.016, at_most=50) == 16
    assert pacer.count_ticks(0.010, 1.0, tick=0.001, lead=0.016, at_most=50) == 6  # 10 ms ahead.
    assert pacer.count_ticks(0.030, 1.0, tick=0.001, lead=0.016, at_most=50) == 1  # Always one.
    assert pacer.count_ticks(0.0, 2.0, tick=0.001, lead=0.016, at_most=50) == 1  # New factor.
    assert pacer.count_ticks(0.0, 0.0, tick=0.001, lead=0.016, at_most=50) == 50  # Flat out.
