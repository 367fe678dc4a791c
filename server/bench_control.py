"""``spikeball bench control``: random strikes from the ready pose, planned, checked and flown.

Strike states are drawn with a fixed seed from the hitting zone of one robot. Each is planned
from the ready pose (`control.build_strike_trajectory`), checked (`control.compute_feasibility`)
and, when feasible, flown in MuJoCo with the operational-space controller computing all four
arms every 1 ms step (the other three hold their ready pose). At ``t_hit`` the paddle face
(MuJoCo's site) is compared with the strike state.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass

import mujoco
import numpy as np


@dataclass(frozen=True, kw_only=True)
class BenchControl:
    """Share of random strikes that are feasible and that arrive on time, and the controller cost."""

    strikes: int = 200
    """Random strike states to draw."""
    seed: int = 0
    """Seed of the strike states."""
    robot: int = 0
    """The striking robot."""
    min_radius: float = 0.3
    """Nearest paddle centre to the base axis [m]."""
    max_radius: float = 0.75
    """Farthest paddle centre from the base axis [m]."""
    max_azimuth: float = 90.0
    """Paddle centre within this angle either side of the base's facing direction [deg]."""
    min_height: float = 0.2
    """Lowest paddle centre [m]."""
    max_height: float = 0.9
    """Highest paddle centre [m]."""
    max_normal_angle: float = 60.0
    """Normal within this angle of the direction from the paddle to the net centre [deg]."""
    max_speed: float = 2.0
    """Largest paddle speed along the normal at contact [m/s]."""
    min_time: float = 0.3
    """Shortest time budget [s]."""
    max_time: float = 0.8
    """Longest time budget [s]."""
    pos_tolerance: float = 0.02
    """Arrival tolerance on position [m]."""
    angle_tolerance: float = 5.0
    """Arrival tolerance on the paddle normal [deg]."""
    speed_tolerance: float = 0.2
    """Arrival tolerance on the paddle velocity [m/s]."""


def _sample_strikes(cmd: BenchControl, cfg, rng: np.random.Generator):
    from control import StrikeGoal

    base = np.array([*cfg.bases[cmd.robot], 0.0])
    yaw = cfg.base_yaw(cmd.robot)
    net = np.array([0.0, 0.0, cfg.net.height])
    strikes = []
    for _ in range(cmd.strikes):
        radius = rng.uniform(cmd.min_radius, cmd.max_radius)
        azimuth = yaw + math.radians(rng.uniform(-cmd.max_azimuth, cmd.max_azimuth))
        pos = base + np.array([radius * math.cos(azimuth), radius * math.sin(azimuth), 0.0])
        pos[2] = rng.uniform(cmd.min_height, cmd.max_height)
        axis = (net - pos) / np.linalg.norm(net - pos)
        # Uniform on the spherical cap of half-angle max_normal_angle around `axis`.
        cos_t = rng.uniform(math.cos(math.radians(cmd.max_normal_angle)), 1.0)
        phi = rng.uniform(0.0, 2.0 * math.pi)
        ref = np.array([0.0, 0.0, 1.0])
        u = np.cross(axis, ref)
        u /= np.linalg.norm(u)
        w = np.cross(axis, u)
        sin_t = math.sqrt(1.0 - cos_t**2)
        normal = cos_t * axis + sin_t * (math.cos(phi) * u + math.sin(phi) * w)
        strikes.append(
            StrikeGoal(
                pos=pos, normal=normal, speed=rng.uniform(0.0, cmd.max_speed),
                t_hit=rng.uniform(cmd.min_time, cmd.max_time),
            )
        )  # fmt: skip
    return strikes


def run_bench_control(cmd: BenchControl) -> int:
    """Plan, check and fly `cmd.strikes` random strikes; print the figures and one JSON line."""
    from control import (
        ArenaKinematics,
        OperationalSpaceController,
        PaddleState,
        build_strike_plan,
    )
    from sim import Physics, paddle_site_name
    from sim.constants import check_robot

    check_robot(cmd.robot)
    physics = Physics()
    m, d = physics.model, physics.data
    kin = ArenaKinematics(m, physics.cfg)
    osc = OperationalSpaceController(kin)
    dt = m.opt.timestep
    site = m.site(paddle_site_name(cmd.robot)).id
    r = cmd.robot
    ready_pos, ready_rot = kin.compute_paddle_transform(r, kin.ready_q)
    ready = PaddleState(pos=ready_pos, rot=ready_rot)
    strikes = _sample_strikes(cmd, physics.cfg, np.random.default_rng(cmd.seed))

    plan_times, feasible, errors, step_costs, reasons = [], [], [], [], {}
    vel6 = np.zeros(6)
    for strike in strikes:
        start = time.perf_counter()
        traj, verdict = build_strike_plan(kin, r, kin.ready_q, ready, strike, ready)
        plan_times.append(time.perf_counter() - start)
        if not verdict.feasible:
            key = verdict.reason.split(" at ")[0].split(" (")[0]
            reasons[key] = reasons.get(key, 0) + 1
            continue
        feasible.append(strike)
        physics.reset()
        physics.set_ball((0.0, 0.0, 1.0))
        targets = osc.build_targets()
        n_hit = int(round(strike.t_hit / dt))
        pos, rot, vel, acc = traj.sample(np.arange(n_hit + 1) * dt)
        for k in range(n_hit):
            targets.pos[r], targets.rot[r], targets.vel[r], targets.acc[r] = (
                pos[k],
                rot[k],
                vel[k],
                acc[k],
            )
            t0 = time.perf_counter()
            tau = osc.update_from_physics(physics, targets)
            step_costs.append(time.perf_counter() - t0)
            physics.set_torques(tau)
            physics.step(1)
        mujoco.mj_forward(m, d)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_SITE, site, vel6, 0)
        p = d.site_xpos[site]
        normal = d.site_xmat[site].reshape(3, 3)[:, 2]
        rel = rot[n_hit].T @ d.site_xmat[site].reshape(3, 3)
        errors.append(
            (
                float(np.linalg.norm(p - strike.pos)),
                math.degrees(math.acos(float(np.clip(normal @ strike.normal, -1.0, 1.0)))),
                float(np.linalg.norm(vel6[3:] - strike.vel)),
                math.degrees(math.acos(float(np.clip((np.trace(rel) - 1) / 2, -1.0, 1.0)))),
            )
        )
    err = np.array(errors).reshape(-1, 4)
    ok = (
        (err[:, 0] <= cmd.pos_tolerance)
        & (err[:, 1] <= cmd.angle_tolerance)
        & (err[:, 2] <= cmd.speed_tolerance)
    )
    costs = np.array(step_costs) * 1e6
    n_feasible = len(feasible)
    share_feasible = n_feasible / cmd.strikes
    share_arrive = float(ok.mean()) if n_feasible else 0.0
    med = np.median(err, axis=0) if n_feasible else np.full(4, np.nan)
    p95 = np.percentile(err, 95, axis=0) if n_feasible else np.full(4, np.nan)
    cost_med = float(np.median(costs)) if costs.size else math.nan
    cost_p95 = float(np.percentile(costs, 95)) if costs.size else math.nan
    print(
        f"strikes: {cmd.strikes} (seed {cmd.seed}, robot {r}), control 1 kHz on a {dt * 1e3:g} ms physics step"
    )
    print(
        f"planner: {n_feasible} feasible ({share_feasible:.1%}), median planning time {np.median(plan_times) * 1e3:.1f} ms"
    )
    for reason, count in sorted(reasons.items(), key=lambda kv: -kv[1]):
        print(f"  infeasible: {count:3d} x {reason}")
    print(
        f"arrived within {cmd.pos_tolerance * 100:g} cm, {cmd.angle_tolerance:g} deg and "
        f"{cmd.speed_tolerance:g} m/s: {int(ok.sum())} of {n_feasible} feasible ({share_arrive:.1%})"
    )
    print(f"position error [mm]:   median {med[0] * 1e3:6.2f}   p95 {p95[0] * 1e3:6.2f}")
    print(
        f"normal error [deg]:    median {med[1]:6.2f}   p95 {p95[1]:6.2f}   (full rotation: {med[3]:.2f} / {p95[3]:.2f})"
    )
    print(f"velocity error [m/s]:  median {med[2]:6.3f}   p95 {p95[2]:6.3f}")
    print(
        f"controller cost, all four arms: median {cost_med:.1f} us/step, p95 {cost_p95:.1f} us ({costs.size} steps)"
    )
    summary = {
        "bench": "control",
        "strikes": cmd.strikes,
        "seed": cmd.seed,
        "feasible_share": round(share_feasible, 4),
        "arrive_share": round(share_arrive, 4),
        "pos_err_median_m": round(float(med[0]), 5),
        "pos_err_p95_m": round(float(p95[0]), 5),
        "angle_err_median_deg": round(float(med[1]), 3),
        "angle_err_p95_deg": round(float(p95[1]), 3),
        "vel_err_median_mps": round(float(med[2]), 4),
        "vel_err_p95_mps": round(float(p95[2]), 4),
        "us_per_step_4_arms": round(cost_med, 2),
        "us_per_step_4_arms_p95": round(cost_p95, 2),
        "control_rate_hz": round(1.0 / dt),
    }
    print(json.dumps(summary))
    return 0
