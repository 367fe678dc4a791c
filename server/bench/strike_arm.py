"""Real-arm strikes for ``spikeball bench strike``: compute_strike -> ArmPlanner -> tracker -> OSC.

Seeded balls come off the net toward one robot (speed factors 0.5-1.5) in the full arena, either
appearing there or known a lead time before (as in games, where the receiving robot plans when the
opponent's spike leaves its paddle), the arm at rest in the ready pose until then. The
robot predicts the path (`control.compute_flight` with contact replay), plans the ball's strike
(`control.ball.compute_strike`; a spike onto the net via `compute_spike_target`, or a pass to its partner
via `compute_pass_target`, alternating) and the arm's motion (`control.ArmPlanner`); when the arm
rejects a strike, later strike times (a longer `ArmTiming` latency), other flight times, then
strike times spread over the in-zone window (`WINDOW_POINTS`, as the strategy offers passes) are
offered until one is accepted.
All four arms then run under `PaddleTracker` + `OperationalSpaceController` at the match's control
rate (`control.driver.ControlRate`), one physics step at
a time (`Physics.step(1, control=...)`). Outcome: struck (the striker's paddle touched the ball),
and on target (spike: the next contact is the net surface; pass: the ball enters the partner's
hitting zone or passes within `pass_tolerance` of the pass target before touching anything).
"""

from __future__ import annotations

import math
import time
from collections import Counter

import numpy as np

from control.arm import ArmPlanner, JointPlan
from control.ball import (
    ArmTiming,
    ContactReplay,
    NoStrike,
    build_flight_config,
    build_hitting_zones,
    compute_flight,
    compute_strike,
    identify_impact_model,
)
from control.ball.intercept import compute_path_windows
from control.driver import ArmDriver
from server.bench.cases import compute_case_target, compute_incoming
from sim import ArenaConfig, ContactKind, Physics
from sim.arena import NET_SURFACE, paddle_geom_name
from sim.constants import NUM_ROBOTS, ROBOT_TEAM, team_robots

DELAYS = (0.05, 0.1, 0.15, 0.2, 0.26, 0.32, 0.4, 0.5)
"""Latencies of the `ArmTiming` given to `compute_strike`, tried in turn while the arm rejects the
strike offered: each pushes the earliest strike time later [s]."""
ARM_SPEED = 1.5
"""Average paddle speed of the `ArmTiming` given to `compute_strike` [m/s]."""
FLIGHT_FACTORS = (1.0, 0.8, 1.25)
"""Flight-time factors of the strike offered, per delay."""
WINDOW_POINTS = (0.5, 0.7, 0.85, 0.95, 0.3, 0.6, 0.78, 0.92)
"""Strike times offered after the delays, as fractions of the first in-zone window (no strike
before them; the arm's reach counted from now with the first latency): the latency's reach
estimate rules out the window's later part, where the arm has the time it needs."""


PARK = (0.0, 0.0, 10.0)
"""Where the ball waits, far above the arena, until it comes off the net [m]."""


def measure_arm_strikes(cfg: ArenaConfig, *, n: int, seed: int, gravity_on: bool,
                        pass_tolerance: float = 0.1, lead: float = 0.0) -> dict:  # fmt: skip
    """Strike `n` seeded incoming balls with the real arms; shares struck and on target.

    `lead` [s]: how long before the ball comes off the net the striker knows its path and may
    start moving (0: the ball appears just off the net; in games the receiving robot plans when
    the opponent's spike leaves the paddle, a spike's flight time before the net). The balls and
    targets are the same whatever the lead.
    """
    physics = Physics(cfg)
    driver = ArmDriver(physics)  # The match's arm driver, at its control rate.
    kin = driver.kin
    driver.osc.update_gravity(gravity_on)  # The planner's dynamics too, before the first step.
    planner = ArmPlanner(kin)
    flight = build_flight_config(cfg, gravity_on=gravity_on)
    replay = ContactReplay(cfg, gravity_on=gravity_on)
    paddle = identify_impact_model(physics.model, paddle_geom_name(0), phase=0.5)
    net = identify_impact_model(physics.model, NET_SURFACE)
    zones = build_hitting_zones(cfg.bases)
    rng = np.random.default_rng(seed)
    ready, zero = kin.ready_q.copy(), np.zeros(7)
    dt = cfg.timestep
    counts: Counter[str] = Counter()
    misses: Counter[str] = Counter()
    plan_ms, strike_ms, offered = [], [], []
    for i in range(n):
        robot = i % NUM_ROBOTS
        kind = "spike" if (i // NUM_ROBOTS) % 2 == 0 else "pass"
        factor = float(rng.uniform(0.5, 1.5))
        pos, vel = compute_incoming(rng, zones[robot], factor, flight)
        physics.reset()
        physics.set_gravity(gravity_on)
        physics.set_ball(pos, vel) if lead <= 0 else physics.set_ball(PARK)
        t0 = round(lead / dt) * dt if lead > 0 else 0.0  # The ball comes off the net then.
        path = compute_flight(pos, vel, cfg=flight, t0=t0, horizon=1.5, replay=replay)
        if not compute_path_windows(path, zones[robot]):
            counts["not entering the zone"] += 1
            continue
        counts[f"{kind} balls"] += 1
        team = ROBOT_TEAM[robot]
        partner = next(j for j in team_robots(team) if j != robot)
        target, T = compute_case_target(kind, robot, path.position(t0 + 0.3 / factor), zones=zones,
                                        net=net, flight=flight, rng=rng)  # fmt: skip
        paddle_pos = kin.compute_paddle_pose(robot, ready)[0]
        tic = time.perf_counter()
        strike, plan, tries, why, arm_why = None, None, 0, "no strike", ""
        for delay, not_before, f in _offers(path, zones[robot]):
            s = compute_strike(
                path, robot=robot, zone=zones[robot], target=target, flight_time=T * f,
                now=0.0, paddle=paddle, flight=flight, paddle_pos=paddle_pos,
                timing=ArmTiming(latency=delay, speed=ARM_SPEED), not_before=not_before,
            )  # fmt: skip
            if isinstance(s, NoStrike):
                why = f"no strike: {s.reason}"
                continue
            tries += 1
            toc = time.perf_counter()
            p = planner.plan_strike(
                robot, ready, zero, now=0.0, t_hit=s.t_hit, face_pos=s.face_pos,
                normal=s.normal, paddle_speed=s.paddle_speed,
            )  # fmt: skip
            strike_ms.append((time.perf_counter() - toc) * 1e3)
            if isinstance(p, JointPlan):
                strike, plan = s, p
                break
            arm_why = " ".join(p.reason.split()[:5]) if "too fast" in p.reason else p.reason
        plan_ms.append((time.perf_counter() - tic) * 1e3)
        offered.append(tries)
        if plan is None or strike is None:
            # The arm's last objection if it saw any strike, else compute_strike's.
            misses[f"arm rejected every strike offered, last: {arm_why}" if arm_why else why] += 1
            continue
        counts[f"{kind} planned"] += 1
        outcome = _fly(physics, driver, planner, plan, robot, partner, kind, strike,
                       target, zones[partner], pass_tolerance, dt,
                       appear=(t0, pos, vel) if t0 > 0 else None)  # fmt: skip
        if outcome == "on target":
            counts[f"{kind} struck"] += 1
            counts[f"{kind} on target"] += 1
        elif outcome.startswith("struck"):
            counts[f"{kind} struck"] += 1
            misses[outcome] += 1
        else:
            misses[outcome] += 1
    balls = counts["spike balls"] + counts["pass balls"]
    struck = counts["spike struck"] + counts["pass struck"]
    on_target = counts["spike on target"] + counts["pass on target"]
    return {
        "balls": n,
        "entering_zone": balls,
        "planned": counts["spike planned"] + counts["pass planned"],
        "struck": struck,
        "on_target": on_target,
        "struck_share": struck / balls if balls else math.nan,
        "on_target_share": on_target / balls if balls else math.nan,
        "counts": dict(counts),
        "misses": dict(misses.most_common()),
        "plan_ms_median": float(np.median(plan_ms)) if plan_ms else math.nan,
        "plan_strike_ms_median": float(np.median(strike_ms)) if strike_ms else math.nan,
        "strikes_offered_median": float(np.median(offered)) if offered else math.nan,
    }


def _offers(path, zone) -> list[tuple[float, float | None, float]]:
    """(latency [s], no strike before [s] or None, flight-time factor) of the strikes offered."""
    offers: list[tuple[float, float | None, float]] = [
        (delay, None, f) for delay in DELAYS for f in FLIGHT_FACTORS
    ]
    lo, hi = compute_path_windows(path, zone)[0]
    offers += [(DELAYS[0], lo + x * (hi - lo), f) for x in WINDOW_POINTS for f in FLIGHT_FACTORS]
    return offers


def _fly(physics, driver, planner, plan, robot, partner, kind, strike, target, zone,
         pass_tolerance, dt, appear=None) -> str:  # fmt: skip
    """Run the arena until the outcome of the strike is known; returns it in words. `appear`:
    ``(time [s], pos [m], vel [m/s])`` of the ball coming off the net, parked until then."""
    ready, zero = planner.kin.ready_q, np.zeros(7)
    holds = [
        planner.plan_move(r, ready, zero, now=0.0, q_goal=ready)
        for r in range(NUM_ROBOTS)
        if r != robot
    ]
    driver.targets = driver.osc.build_targets()
    driver.reset([plan, *holds])
    d = physics.data
    control, period = driver.compute_torques, driver.rate.period

    struck = False
    t_stop = strike.t_arrive + 0.4
    while d.time < t_stop:
        if appear is not None and d.time >= appear[0] - 0.5 * dt:
            physics.set_ball(appear[1], appear[2])
            appear = None
        result = physics.step(1, control=control, period=period)  # The match's rate.
        if appear is not None:
            continue  # The parked ball touches nothing that counts.
        if result.diverged:
            return f"diverged: {result.diverged}"
        fault = driver.take_fault()
        if fault is not None:
            return f"controller failed: {fault}"
        for e in result.events:
            if not e.begin:
                continue
            if not struck:
                if e.kind is ContactKind.PADDLE and e.robot == robot:
                    struck = True
                    continue
                return f"missed: ball touched {e.kind.name.lower()} first"
            if e.kind is ContactKind.PADDLE and e.robot == robot:
                continue  # The same touch re-detected within the contact.
            if kind == "spike":
                return (
                    "on target"
                    if e.kind is ContactKind.NET
                    else f"struck, then {e.kind.name.lower()}"
                )
            return f"struck, pass then {e.kind.name.lower()}"
        if struck and kind == "pass":
            ball = physics.ball_pos()
            if zone.contains(ball) or np.linalg.norm(ball - target) <= pass_tolerance:
                return "on target"
    return "struck, no outcome in time" if struck else "missed: no touch"
