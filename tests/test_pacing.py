"""Pacing against a (fake, deterministic) wall clock."""

from __future__ import annotations

import pytest

from server.pacing import Pacer


class _Clock:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t

    def sleep(self, dt: float) -> None:
        assert dt >= 0
        self.t += dt


def test_pacer_holds_the_requested_realtime_factor():
    clock = _Clock()
    pacer = Pacer(clock=clock, sleep=clock.sleep)
    for k in range(1001):
        pacer.update(k * 0.001, 2.0)
    assert clock.t - 100.0 == pytest.approx(0.5)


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
