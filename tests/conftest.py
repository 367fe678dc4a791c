"""Shared fixtures: a compiled arena and a fresh Physics per test."""

from __future__ import annotations

import mujoco
import pytest

from sim import ArenaConfig, Physics, build_mj_model


@pytest.fixture(scope="session")
def mj_model() -> mujoco.MjModel:
    """The default arena, compiled once."""
    return build_mj_model(ArenaConfig())


@pytest.fixture
def physics() -> Physics:
    """A fresh default Physics at the ready pose."""
    return Physics()
