"""``spikeball bench control``: random strikes from the ready pose, planned in joint space and flown.

Strike states are drawn with a fixed seed from the hitting zone of one robot. Each is planned
from the ready pose by `control.ArmPlanner.plan_strike` (inverse kinematics, joint-space
profile, limit and inverse-dynamics checks) and, when feasible, flown in MuJoCo: at the match's
control rate (`control.driver.ArmDriver`, its `ControlRate`): around the contact
`control.PaddleTracker` turns the striking arm's joint plan into paddle targets for its
operational-space law, and computed torque drives the other three (holding their ready pose) and
the striking arm before that. At
``t_hit`` the paddle face (MuJoCo's site; the back face when the plan strikes with it) is
compared with the strike state.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass

import mujoco
import numpy as np

from sim.config import check_count, check_range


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

    def check(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        check_count("strikes", self.strikes, 1, 100_000)
        check_count("seed", self.seed, 0, 2**63 - 1)
        check_count("robot", self.robot, 0, 3)
        for low, high in (("min_radius", "max_radius"), ("min_height", "max_height"),
                          ("min_time", "max_time")):  # fmt: skip
            check_range(low, getattr(self, low), 0.0, 10.0)
            check_range(high, getattr(self, high), getattr(self, low), 10.0)
        for name in ("max_azimuth", "max_normal_angle"):
            check_range(name, getattr(self, name), 0.0, 180.0)
        for name in ("max_speed", "pos_tolerance", "angle_tolerance", "speed_tolerance"):
            check_range(name, getattr(self, name), 1e-6, 100.0)


@dataclass(frozen=True, kw_only=True)
class Strike:
    """One drawn strike state."""

    pos: np.ndarray
    """Face centre at contact [m]."""
    normal: np.ndarray
    """Unit face normal at contact."""
    speed: float
    """Paddle speed along the normal [m/s]."""
    t_hit: float
    """Time from the start to contact [s]."""

    @property
    def vel(self) -> np.ndarray:
        """Paddle velocity at contact [m/s]."""
        return self.speed * self.normal


def sample_strikes(cmd: BenchControl, cfg, rng: np.random.Generator) -> list[Strike]:
    """The benchmark's strike states, drawn from `rng`."""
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
            Strike(
                pos=pos, normal=normal, speed=rng.uniform(0.0, cmd.max_speed),
                t_hit=rng.uniform(cmd.min_time, cmd.max_time),
            )
        )  # fmt: skip
    return strikes


def _timed(fn, costs: list[float]):
    """`fn`, the wall time of each call appended to `costs` [s]."""

    def timed(*args, **kwargs):
        start = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            costs.append(time.perf_counter() - start)

    return timed


def run_bench_control(cmd: BenchControl) -> int:
    """Plan, check and fly `cmd.strikes` random strikes; print the figures and one JSON line."""
    from control.arm import ArmPlanner, PlanFailure
    from control.driver import ArmDriver
    from sim import Physics, paddle_site_name
    from sim.constants import NUM_ROBOTS, check_robot

    check_robot(cmd.robot)
    physics = Physics()
    m, d = physics.model, physics.data
    driver = ArmDriver(physics)  # The match's arm driver, at its control rate.
    kin, tracker, rate = driver.kin, driver.tracker, driver.rate
    osc = driver.arm_oscs[cmd.robot]  # The striking arm's law (around its contact).
    planner = ArmPlanner(kin)
    dt = m.opt.timestep
    site = m.site(paddle_site_name(cmd.robot)).id
    r = cmd.robot
    thickness = physics.cfg.paddle.thickness
    strikes = sample_strikes(cmd, physics.cfg, np.random.default_rng(cmd.seed))
    ready, zero = kin.ready_q.copy(), np.zeros(7)
    holds = [
        planner.plan_move(i, ready, zero, now=0.0, q_goal=ready)
        for i in range(NUM_ROBOTS)
        if i != r
    ]

    plan_times: list[float] = []
    errors: list[tuple[float, float, float, float]] = []  # position, angle, spin, speed errors
    reasons: dict[str, int] = {}
    vel6 = np.zeros(6)
    n_feasible = 0
    track_costs: list[float] = []
    osc_costs: list[float] = []
    both_costs: list[float] = []
    setattr(tracker, "update_targets", _timed(tracker.update_targets, track_costs))  # noqa: B010
    setattr(osc, "update_from_physics", _timed(osc.update_from_physics, osc_costs))  # noqa: B010
    control = _timed(driver.compute_torques, both_costs)
    for strike in strikes:
        start = time.perf_counter()
        plan = planner.plan_strike(
            r, ready, zero, now=0.0, t_hit=strike.t_hit, face_pos=strike.pos,
            normal=strike.normal, paddle_speed=strike.speed,
        )  # fmt: skip
        plan_times.append(time.perf_counter() - start)
        if isinstance(plan, PlanFailure):
            words = plan.reason.split()
            # "too fast: joint 2 speed ..." -> "too fast: joint 2 speed"; else up to a figure.
            key = " ".join(words[:5]) if words[:2] == ["too", "fast:"] else plan.reason
            key = (
                key.split(" needs")[0].split(" leaves")[0] if words[:2] != ["too", "fast:"] else key
            )
            reasons[key] = reasons.get(key, 0) + 1
            continue
        n_feasible += 1
        physics.reset()
        physics.set_ball((0.0, 0.0, 1.0))
        driver.targets = osc.build_targets()
        driver.reset([plan, *holds])
        steps = int(round(strike.t_hit / dt))
        physics.step(steps, control=control, period=rate.period)  # The match's control rate.
        if driver.take_fault() is not None:
            reasons["controller failed"] = reasons.get("controller failed", 0) + 1
        mujoco.mj_forward(m, d)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_SITE, site, vel6, 0)
        rot = d.site_xmat[site].reshape(3, 3)
        # The face the plan strikes with: the site's (+z) or the back face (-z).
        side = 1.0 if rot[:, 2] @ strike.normal >= 0 else -1.0
        face = d.site_xpos[site] - (0.0 if side > 0 else thickness) * rot[:, 2]
        errors.append(
            (
                float(np.linalg.norm(face - strike.pos)),
                math.degrees(math.acos(float(np.clip(side * rot[:, 2] @ strike.normal, -1, 1)))),
                float(np.linalg.norm(vel6[3:] - strike.vel)),
                float(np.linalg.norm(vel6[:3])),
            )
        )
    err = np.array(errors).reshape(-1, 4)
    ok = (
        (err[:, 0] <= cmd.pos_tolerance)
        & (err[:, 1] <= cmd.angle_tolerance)
        & (err[:, 2] <= cmd.speed_tolerance)
    )
    share_feasible = n_feasible / cmd.strikes
    share_arrive = float(ok.mean()) if n_feasible else 0.0
    med = np.median(err, axis=0) if n_feasible else np.full(4, np.nan)
    p95 = np.percentile(err, 95, axis=0) if n_feasible else np.full(4, np.nan)
    costs = {
        name: np.array(values) * 1e6
        for name, values in (("tracker", track_costs), ("osc", osc_costs), ("both", both_costs))
    }
    stat = {
        name: (float(np.median(c)), float(np.percentile(c, 95))) if c.size else (math.nan,) * 2
        for name, c in costs.items()
    }
    plan_ms = np.array(plan_times) * 1e3
    print(
        f"strikes: {cmd.strikes} (seed {cmd.seed}, robot {r}), control "
        f"{1.0 / (dt * rate.period):g} Hz on a {dt * 1e3:g} ms physics step"
    )
    print(
        f"planner: {n_feasible} feasible ({share_feasible:.1%}); planning time median "
        f"{np.median(plan_ms):.2f} ms, p95 {np.percentile(plan_ms, 95):.2f} ms, max {plan_ms.max():.2f} ms"
    )
    for reason, count in sorted(reasons.items(), key=lambda kv: -kv[1]):
        print(f"  infeasible: {count:3d} x {reason}")
    print(
        f"arrived within {cmd.pos_tolerance * 100:g} cm, {cmd.angle_tolerance:g} deg and "
        f"{cmd.speed_tolerance:g} m/s: {int(ok.sum())} of {n_feasible} feasible ({share_arrive:.1%})"
    )
    print(f"position error [mm]:   median {med[0] * 1e3:6.2f}   p95 {p95[0] * 1e3:6.2f}")
    print(f"normal error [deg]:    median {med[1]:6.2f}   p95 {p95[1]:6.2f}")
    print(f"velocity error [m/s]:  median {med[2]:6.3f}   p95 {p95[2]:6.3f}")
    print(f"angular speed at contact [rad/s]: median {med[3]:.2f}   p95 {p95[3]:.2f}")
    for name, label in (
        ("tracker", "PaddleTracker, striking arm"),
        ("osc", "OSC, striking arm"),
        ("both", "all four arms' torques (either law, servo references)"),
    ):
        print(
            f"cost per computation of the law, {label}: median "
            f"{stat[name][0]:.1f} us, p95 {stat[name][1]:.1f} us"
        )
    summary = {
        "bench": "control",
        "planner": "joint-space",
        "strikes": cmd.strikes,
        "seed": cmd.seed,
        "feasible_share": round(share_feasible, 4),
        "arrive_share": round(share_arrive, 4),
        "plan_ms_median": round(float(np.median(plan_ms)), 3),
        "plan_ms_p95": round(float(np.percentile(plan_ms, 95)), 3),
        "pos_err_median_m": round(float(med[0]), 5),
        "pos_err_p95_m": round(float(p95[0]), 5),
        "angle_err_median_deg": round(float(med[1]), 3),
        "angle_err_p95_deg": round(float(p95[1]), 3),
        "vel_err_median_mps": round(float(med[2]), 4),
        "vel_err_p95_mps": round(float(p95[2]), 4),
        "angvel_median_radps": round(float(med[3]), 3),
        "us_per_step_tracker": round(stat["tracker"][0], 2),
        "us_per_step_osc": round(stat["osc"][0], 2),
        "us_per_step_4_arms": round(stat["both"][0], 2),
        "us_per_step_4_arms_p95": round(stat["both"][1], 2),
        "control_rate_hz": round(1.0 / (dt * rate.period)),
        "servo": rate.servo,
        "infeasible": reasons,
    }
    print(json.dumps(summary))
    return 0
