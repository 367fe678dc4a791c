"""``spikeball bench strike``: flight prediction and strike planning measured against MuJoCo.

1. Prediction: seeded balls dropped onto the net (gravity on) or thrown at it (gravity off) in the
   real arena; error of the predicted position 1 s later, with the contact replay and with the
   closed-form net model.
2. Strikes: seeded incoming balls (speed factors 0.5-1.5) into each robot's hitting zone; the
   strike is planned (spike onto the net or pass to the partner) and a kinematic paddle performs
   it; reports how far from its target the ball arrives. The kinematic paddle is a heavy (50 kg),
   gravity-compensated free body launched at the planned paddle velocity, so it moves on its line
   untouched by the light ball. Not a mocap body: MuJoCo's solver sees a mocap body at zero
   velocity, so its contacts miss the relative velocity (the damping term is wrong), and welding a
   free body to a moving mocap body damps the free body too (measured: a weld slows a 1 m/s paddle
   to 0.33 m/s within 30 ms).
3. Real arms (`server.bench.strike_arm`): seeded incoming balls struck by the Pandas under
   `ArmPlanner` + `PaddleTracker` + `OperationalSpaceController` in the full arena, gravity on
   and off; shares struck and on target.
"""

from __future__ import annotations

import json
import math
import statistics
import time
from dataclasses import dataclass

import mujoco
import numpy as np

from control.ball.flight import build_flight_config, compute_flight
from control.ball.impact import ImpactModel, identify_impact_model
from control.ball.intercept import build_hitting_zones
from control.ball.net_replay import ContactReplay
from control.ball.strike import NoStrike, StrikeState, compute_strike
from server.bench.cases import (
    compute_case_target,
    compute_drop_cases,
    compute_incoming,
)
from sim.arena import BALL, NET_SURFACE, build_arena_spec, paddle_geom_name
from sim.config import ArenaConfig, check_count
from sim.physics import Physics

_PARK = (
    0.0,
    0.0,
    -3.0,
)  # Where the kinematic paddle waits, below the ground (it collides with the ball only).


@dataclass(frozen=True, kw_only=True)
class BenchStrike:
    """Prediction error and kinematic-paddle strike accuracy."""

    drops: int = 40
    """Prediction cases per gravity setting."""
    strikes: int = 200
    """Incoming balls struck by the kinematic paddle."""
    arm_strikes: int = 200
    """Incoming balls struck by the real arms, per gravity setting."""
    seed: int = 0
    """Seed of every random choice."""
    lead: float = 0.4
    """The real arms also strike the same balls known this long before they come off the net, as
    in games (the receiving robot plans when the opponent's spike leaves the paddle, a spike's
    flight time of 0.4 s at ball speed 1 before the net); 0 skips that [s]."""

    def check(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        check_count("drops", self.drops, 1, 100_000)
        check_count("strikes", self.strikes, 1, 100_000)
        check_count("arm_strikes", self.arm_strikes, 0, 100_000)
        check_count("seed", self.seed, 0, 2**63 - 1)
        if not (isinstance(self.lead, (int, float)) and 0.0 <= self.lead <= 2.0):
            raise ValueError(f"--lead must be a number in [0, 2] [s], got {self.lead!r}")


class KinematicPaddle:
    """The arena (robots not colliding) plus a paddle driven along a planned straight line."""

    def __init__(self, cfg: ArenaConfig | None = None, *, gravity_on: bool = True) -> None:
        self.cfg = cfg or ArenaConfig()
        arena = build_arena_spec(self.cfg).compile()
        spec = build_arena_spec(self.cfg)
        for geom in spec.geoms:
            if geom.name.startswith("robot"):
                geom.contype, geom.conaffinity = 0, 0
        src = arena.geom(paddle_geom_name(0))
        body = spec.worldbody.add_body(name="kin/paddle", pos=list(_PARK), gravcomp=1.0)
        body.add_freejoint(name="kin/paddle")
        body.add_geom(
            name="kin/paddle",
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            size=list(src.size),
            mass=50.0,
            solref=list(src.solref),
            solimp=list(src.solimp),
            friction=list(src.friction),
            priority=int(src.priority[0]),
            condim=int(src.condim[0]),
            contype=0,
            conaffinity=1,
        )
        for key in list(spec.keys):
            spec.delete(key)
        self.model = spec.compile()
        self.model.opt.gravity[:] = (0.0, 0.0, -self.cfg.gravity if gravity_on else 0.0)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._ball = m.joint(BALL)
        self._pad = m.joint("kin/paddle")
        self._ball_geom = m.geom(BALL).id
        self._net_geom = m.geom(NET_SURFACE).id
        self.half_thickness = float(src.size[1])

    def run(self, pos, vel, strike: StrikeState, *, until: float) -> dict:
        """Fly the ball from `pos`, `vel` at time 0 and strike it as planned; report the outcome."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        qa, va = self._ball.qposadr[0], self._ball.dofadr[0]
        pa, pv = self._pad.qposadr[0], self._pad.dofadr[0]
        d.qpos[qa : qa + 3], d.qpos[qa + 3 : qa + 7], d.qvel[va : va + 3] = pos, (1, 0, 0, 0), vel
        centre_hit = strike.face_pos - self.half_thickness * strike.normal
        v_p = strike.paddle_vel
        t_in, t_out = strike.t_hit - 0.05, strike.t_exit + 0.03
        net_hit, placed, parked, at_arrival = None, False, False, None
        dt = m.opt.timestep
        steps = round(until / dt)
        for _ in range(steps):
            t = d.time
            if not placed and t + 0.5 * dt >= t_in:
                c = centre_hit + v_p * (t - strike.t_hit)
                d.qpos[pa : pa + 3], d.qpos[pa + 3 : pa + 7], d.qvel[pv : pv + 3] = (
                    c,
                    strike.wxyz,
                    v_p,
                )
                d.qvel[pv + 3 : pv + 6] = 0.0
                placed = True
            elif placed and not parked and t + 0.5 * dt >= t_out:
                d.qpos[pa : pa + 3], d.qvel[pv : pv + 6] = _PARK, 0.0
                parked = True
            mujoco.mj_step(m, d)
            if at_arrival is None and d.time >= strike.t_arrive - 1e-9:
                at_arrival = d.qpos[qa : qa + 3].copy()
            if net_hit is None and d.time > strike.t_exit:
                for g1, g2 in d.contact.geom[: d.ncon]:
                    if {int(g1), int(g2)} == {self._ball_geom, self._net_geom}:
                        net_hit = d.qpos[qa : qa + 3].copy()
            if at_arrival is not None and (net_hit is not None or d.time > strike.t_arrive + 0.1):
                break
        return {"at_arrival": at_arrival, "net_hit": net_hit}


def measure_prediction(cfg: ArenaConfig, *, grav: bool, n: int, seed: int) -> dict:
    """Prediction error at a 1 s horizon against the real arena (replay and closed-form model)."""
    physics = Physics(cfg)
    physics.set_gravity(grav)
    flight = build_flight_config(cfg, gravity_on=grav)
    replay = ContactReplay(cfg, gravity_on=grav)
    net = identify_impact_model(physics.model, NET_SURFACE, gravity=cfg.gravity)
    rng = np.random.default_rng(seed)
    err_replay, err_model, cost = [], [], []
    for pos, vel in compute_drop_cases(rng, grav, n, cfg):
        physics.set_ball(pos, vel)
        t0 = physics.time
        tic = time.perf_counter()
        path = compute_flight(pos, vel, cfg=flight, t0=t0, horizon=1.0, replay=replay)
        cost.append(time.perf_counter() - tic)
        model_path = compute_flight(pos, vel, cfg=flight, t0=t0, horizon=1.0, net=net)
        result = physics.step(round(1.0 / cfg.timestep))
        if any(e.kind.name != "NET" for e in result.events) or not path.contacts:
            continue  # Touched an arm or the ground: not free flight.
        real = physics.ball_pos()
        err_replay.append(float(np.linalg.norm(path.position(t0 + 1.0) - real)))
        err_model.append(float(np.linalg.norm(model_path.position(t0 + 1.0) - real)))
    return {
        "cases": len(err_replay),
        "replay_max_m": max(err_replay),
        "model_median_m": statistics.median(err_model),
        "model_max_m": max(err_model),
        "predict_ms": 1e3 * statistics.median(cost),
    }


def measure_strikes(cfg: ArenaConfig, *, n: int, seed: int) -> dict:
    """Plan spikes and passes for seeded incoming balls; strike them with the kinematic paddle."""
    flight = build_flight_config(cfg)
    replay = ContactReplay(cfg)
    kin = KinematicPaddle(cfg)
    arena = build_arena_spec(cfg).compile()
    paddle: ImpactModel = identify_impact_model(arena, paddle_geom_name(0), phase=0.5)
    net = identify_impact_model(arena, NET_SURFACE)
    zones = build_hitting_zones(cfg.bases)
    rng = np.random.default_rng(seed)
    errors: dict[str, list[float]] = {"spike": [], "pass": []}
    no_strike: dict[str, int] = {}
    speeds = []
    for i in range(n):
        robot = i % 4
        kind = "spike" if (i // 4) % 2 == 0 else "pass"
        factor = float(rng.uniform(0.5, 1.5))
        pos, vel = compute_incoming(rng, zones[robot], factor, flight)
        path = compute_flight(pos, vel, cfg=flight, horizon=1.5, replay=replay)
        hit_guess = path.position(0.3 / factor)
        target, T = compute_case_target(kind, robot, hit_guess, zones=zones, net=net,
                                        flight=flight, rng=rng)  # fmt: skip
        plan = compute_strike(
            path,
            robot=robot,
            zone=zones[robot],
            target=target,
            flight_time=T,
            now=0.0,
            paddle=paddle,
            flight=flight,
        )
        if isinstance(plan, NoStrike):
            no_strike[plan.reason] = no_strike.get(plan.reason, 0) + 1
            continue
        speeds.append(plan.paddle_speed)
        out = kin.run(pos, vel, plan, until=plan.t_arrive + 0.2)
        hit = out["net_hit"] if kind == "spike" else out["at_arrival"]
        errors[kind].append(math.inf if hit is None else float(np.linalg.norm(hit - target)))
    summary = {"planned": sum(len(v) for v in errors.values()), "no_strike": no_strike}
    for kind, errs in errors.items():
        if errs:
            summary[f"{kind}_n"] = len(errs)
            summary[f"{kind}_median_m"] = statistics.median(errs)
            summary[f"{kind}_p95_m"] = float(np.percentile(errs, 95))
            summary[f"{kind}_max_m"] = max(errs)
            summary[f"{kind}_within_5cm"] = sum(e <= 0.05 for e in errs) / len(errs)
    summary["paddle_speed_max"] = max(speeds) if speeds else math.nan
    summary["paddle_model"] = {
        "restitution": paddle.restitution,
        "tangential": paddle.tangential,
        "duration_s": paddle.duration,
    }
    return summary


def run_bench_strike(cmd: BenchStrike) -> int:
    """Print the prediction and strike figures, then one JSON line."""
    cfg = ArenaConfig()
    out: dict = {"bench": "strike"}
    for grav in (True, False):
        res = measure_prediction(cfg, grav=grav, n=cmd.drops, seed=cmd.seed)
        label = "gravity on " if grav else "gravity off"
        print(
            f"prediction, {label}: {res['cases']} free flights with a net bounce, error at 1 s: replay max "
            f"{res['replay_max_m'] * 1e3:.2g} mm; closed-form net model median {res['model_median_m'] * 100:.1f} cm, "
            f"max {res['model_max_m'] * 100:.1f} cm; {res['predict_ms']:.2f} ms per prediction"
        )
        out["gravity_on" if grav else "gravity_off"] = res
    tic = time.perf_counter()
    res = measure_strikes(cfg, n=cmd.strikes, seed=cmd.seed)
    pm = res["paddle_model"]
    print(
        f"paddle impact model: e={pm['restitution']:.4f} c_t={pm['tangential']:.4f} "
        f"contact {pm['duration_s'] * 1e3:.2f} ms"
    )
    print(
        f"kinematic paddle: {res['planned']} of {cmd.strikes} strikes planned; no strike: {res['no_strike']}"
    )
    for kind in ("spike", "pass"):
        if f"{kind}_n" in res:
            print(
                f"  {kind}: n={res[f'{kind}_n']} error median {res[f'{kind}_median_m'] * 100:.2f} cm, "
                f"p95 {res[f'{kind}_p95_m'] * 100:.2f} cm, max {res[f'{kind}_max_m'] * 100:.2f} cm, "
                f"within 5 cm {res[f'{kind}_within_5cm']:.1%}"
            )
    print(
        f"  largest paddle speed {res['paddle_speed_max']:.2f} m/s; {time.perf_counter() - tic:.1f} s"
    )
    out["strikes"] = res
    from server.bench.strike_arm import measure_arm_strikes

    leads = (0.0, cmd.lead) if cmd.lead > 0 else (0.0,)
    for lead, grav in ((lead, grav) for lead in leads for grav in (True, False)):
        tic = time.perf_counter()
        res = measure_arm_strikes(cfg, n=cmd.arm_strikes, seed=cmd.seed, gravity_on=grav,
                                  lead=lead)  # fmt: skip
        label = ("gravity on " if grav else "gravity off") + (
            f", known {lead:.2f} s before the net" if lead else ""
        )
        c = res["counts"]
        print(
            f"real arms, {label}: {res['entering_zone']} of {res['balls']} balls enter the zone; "
            f"{res['planned']} planned, {res['struck']} struck ({res['struck_share']:.1%}), "
            f"{res['on_target']} on target ({res['on_target_share']:.1%}); spikes "
            f"{c.get('spike on target', 0)}/{c.get('spike balls', 0)}, passes "
            f"{c.get('pass on target', 0)}/{c.get('pass balls', 0)}; planning median "
            f"{res['plan_ms_median']:.0f} ms over {res['strikes_offered_median']:.0f} strikes offered "
            f"({res['plan_strike_ms_median']:.1f} ms per plan_strike); "
            f"{time.perf_counter() - tic:.0f} s"
        )
        for why, count in res["misses"].items():
            print(f"    miss: {count:3d} x {why}")
        key = "arm_gravity_on" if grav else "arm_gravity_off"
        out[key + ("_lead" if lead else "")] = {**res, "lead_s": lead}
    print(json.dumps(out, default=float))
    return 0
