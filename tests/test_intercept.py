"""Hitting-zone windows in closed form, and the choice of the responding robot."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from control.ball.flight import build_flight_config, compute_flight
from control.ball.intercept import (
    ArmTiming,
    HittingZone,
    build_hitting_zones,
    compute_intercept,
    compute_path_windows,
)
from sim import ArenaConfig

CFG = ArenaConfig()
NO_G = build_flight_config(CFG, gravity_on=False, horizon=3.0)
G = build_flight_config(CFG, horizon=1.5)
ZONE = HittingZone(center=(0.0, 0.0), r_min=0.3, r_max=0.75, z_min=0.2, z_max=0.9)


def test_vertical_ball_inside_the_annulus_is_in_zone_while_in_the_height_window():
    path = compute_flight((0.7, 0.0, 1.5), (0.0, 0.0, 0.0), cfg=G, horizon=1.0)
    (lo, hi), *rest = compute_path_windows(path, ZONE)
    assert rest == []
    assert path.position(lo)[2] == pytest.approx(0.9, abs=1e-9)
    assert path.position(hi)[2] == pytest.approx(0.2, abs=1e-9)


def test_vertical_ball_outside_the_annulus_is_never_in_zone():
    path = compute_flight((0.1, 0.0, 1.5), (0.0, 0.0, 0.0), cfg=G, horizon=1.0)
    assert compute_path_windows(path, ZONE) == []


def test_ball_missing_the_outer_circle_has_no_window():
    path = compute_flight((-2.0, 1.0, 0.5), (1.0, 0.0, 0.0), cfg=NO_G)
    assert compute_path_windows(path, ZONE) == []


def test_tangent_ball_touches_the_zone_at_one_instant():
    path = compute_flight((-2.0, 0.75, 0.5), (1.0, 0.0, 0.0), cfg=NO_G)
    (lo, hi), *_ = compute_path_windows(path, ZONE)
    assert hi - lo < 1e-6 and lo == pytest.approx(2.0, abs=1e-6)


def test_straight_ball_through_the_centre_has_two_windows_around_the_inner_circle():
    path = compute_flight((-2.0, 0.0, 0.5), (1.0, 0.0, 0.0), cfg=NO_G)
    windows = compute_path_windows(path, ZONE)
    assert windows == [pytest.approx((1.25, 1.7)), pytest.approx((2.3, 2.75))]


FAR = HittingZone(center=(2.0, 0.0), r_min=0.3, r_max=0.75, z_min=0.2, z_max=0.9)
"""A zone clear of the set: only the ground or the horizon ends a path through it."""


def _on_boundary(zone: HittingZone, p, tol: float = 1e-6) -> bool:
    rho = math.hypot(p[0] - zone.center[0], p[1] - zone.center[1])
    gaps = (rho - zone.r_min, rho - zone.r_max, p[2] - zone.z_min, p[2] - zone.z_max)
    return min(abs(x) for x in gaps) < tol


@settings(max_examples=100, deadline=None)
@given(
    st.floats(0.31, 0.74), st.floats(-math.pi, math.pi), st.floats(0.21, 0.89),
    st.tuples(*[st.floats(-3, 3)] * 2, st.floats(-3, 1)), st.floats(0.05, 0.5), st.booleans(),
)  # fmt: skip
def test_window_edges_lie_on_the_zone_boundary_and_inside_points_are_inside(
    rho, angle, z, vel, t_in, gravity_on
):
    """A ball made to pass through a point inside the zone at `t_in`: a window covers `t_in`, every
    edge not at the path's ends lies on the zone's boundary, and points within are inside."""
    cfg = G if gravity_on else NO_G
    point = np.array([FAR.center[0] + rho * math.cos(angle), rho * math.sin(angle), z])
    # Back along the grid parabola p(s) = p0 + (v0 + g dt/2) s + g s^2 / 2 to s = 0.
    g, v_in = cfg.g_vec, np.array(vel)
    v0 = v_in - g * t_in
    p0 = point - (v0 + 0.5 * cfg.timestep * g) * t_in - 0.5 * g * t_in**2
    path = compute_flight(p0, v0, cfg=cfg, horizon=1.0)
    assume(path.ok and path.t_end > t_in)  # Not through the ground on the way.
    windows = compute_path_windows(path, FAR)
    assert any(lo - 1e-9 <= t_in <= hi + 1e-9 for lo, hi in windows), windows
    for lo, hi in windows:
        for t in (lo, hi):
            if 1e-9 < t < path.t_end - 1e-9:
                assert _on_boundary(FAR, path.position(t)), (t, path.position(t))
        for t in np.linspace(lo, hi, 7):
            assert FAR.contains(path.position(t), tol=1e-6)


def test_earliest_eligible_robot_is_chosen_and_ineligible_ones_are_skipped():
    zones = build_hitting_zones(CFG.bases)
    # Along +x at y = 1: passes robot 1's zone (-1, 1) first, then robot 0's (1, 1).
    path = compute_flight((-2.2, 1.0, 0.5), (1.5, 0.0, 0.0), cfg=NO_G)
    timing = ArmTiming(latency=0.0, speed=100.0)
    first = compute_intercept(path, zones, now=0.0, timing=timing)
    assert first is not None and first.robot == 1
    later = compute_intercept(path, zones, now=0.0, eligible=[0, 3], timing=timing)
    assert later is not None and later.robot == 0 and later.time > first.time
    assert compute_intercept(path, zones, now=0.0, eligible=[2, 3], timing=timing) is None


def test_intercept_waits_for_the_arm_to_get_there():
    zones = build_hitting_zones(CFG.bases)
    path = compute_flight((-2.2, 1.0, 0.5), (1.5, 0.0, 0.0), cfg=NO_G)
    slow = compute_intercept(
        path, zones, now=0.0, eligible=[1], timing=ArmTiming(latency=0.6, speed=1.0)
    )
    fast = compute_intercept(
        path, zones, now=0.0, eligible=[1], timing=ArmTiming(latency=0.0, speed=100.0)
    )
    assert slow is not None and fast is not None and slow.time >= 0.6 > fast.time


def test_invalid_path_has_no_intercept():
    path = compute_flight((np.nan, 0, 0), (0, 0, 0), cfg=G)
    assert compute_intercept(path, build_hitting_zones(CFG.bases), now=0.0) is None
