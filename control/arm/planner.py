"""Joint-space strike planning: inverse kinematics at the contact, ramp-cruise-ramp profiles.

A strike (`ArmPlanner.plan_strike`, or `plan_strike_steps` a few ms at a time) is planned in four
steps:

1. Strike pose (`control.arm.strike_pose`): inverse kinematics of the face centre and normal
   (`control.arm.ik`), roll free, from several seeds, for the front face of the disk; candidates
   are ranked by the time their joint travel takes at the speed limits. The back face (the same
   geom) is solved and tried the same way only when no front-face candidate makes the strike.
2. Joint velocity at contact (`control.arm.contact_velocity`): ``dq = dq_r + J_W^+ ([s n; 0] -
   J dq_r)`` with the speed-weighted pseudo-inverse ``J_W^+ = W^-1 J^T (J W^-1 J^T)^-1``,
   ``W = diag(1/v_max^2)``, and ``dq_r`` the mean approach velocity (the one free direction of
   the 7-joint arm is spent on matching it), blended toward a tilting normal. When every blend
   leaves the approach over budget (by less than `ArmPlanConfig.approach_max_ratio`), the contact
   velocity minimising the approach's worst speed or acceleration ratio (min-max over the null
   space of the paddle's linear velocity, spin free, tilt rate bounded) is tried.
3. Approach from ``(q0, dq0)`` to ``(q_hit, dq_hit)``: the ramp-cruise-ramp profile
   (`control.arm.joint_plan`, ramp lengths per joint) within the speed and acceleration budgets;
   follow-through and return to the ready pose: moves to rest (`control.arm.moves`).
4. Check every `ArmPlanConfig.check_dt` along the whole plan: joint position limits (with margin),
   speed limits and the torque limits by inverse dynamics (Pinocchio RNEA, gravity as the
   kinematics has it). The first candidate passing wins; else a `PlanFailure` says why the best
   front-face one failed (or the back face's best, when the front had none).
"""

from __future__ import annotations

import math
from collections.abc import Generator
from dataclasses import dataclass

import numpy as np

from control.arm.contact_velocity import compute_approach_velocity, compute_contact_velocities
from control.arm.joint_plan import (
    JointPlan,
    build_joint_plan,
    compute_limit_violation,
    compute_quintic,
    compute_ramp_pieces,
    compute_ramp_profile,
)
from control.arm.memo import Memo, compute_memo_key, run_to_end
from control.arm.moves import build_move_budget, compute_follow_through, compute_move_time
from control.arm.plan_config import ArmPlanConfig
from control.arm.strike_pose import compute_strike_poses
from control.kinematics import NQ, ArenaKinematics
from sim.constants import check_robot


@dataclass(frozen=True, kw_only=True)
class PlanFailure:
    """An explicit "cannot do this strike", with the reason."""

    reason: str
    """Why (names the joint and the figure when a limit is the cause)."""


def _vector(name: str, value, size: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.shape != (size,) or not np.isfinite(arr).all():
        raise ValueError(f"`{name}` must be {size} finite numbers, got {value!r}")
    return arr


def _scalar(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ValueError(f"`{name}` must be a finite number, got {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"`{name}` must be a finite number, got {value!r}")
    return float(value)


class ArmPlanner:
    """Plans strikes and moves of the four arms in joint space (see the module docstring)."""

    def __init__(self, kin: ArenaKinematics, cfg: ArmPlanConfig | None = None) -> None:
        self.kin = kin
        self.cfg = cfg = cfg or ArmPlanConfig()
        self._lo = kin.lower + cfg.limit_margin
        self._hi = kin.upper - cfg.limit_margin
        self._speed = kin.speed_limits * cfg.speed_margin
        self._acc = np.asarray(cfg.acc_limits, dtype=float)
        self._w_inv = kin.speed_limits**2
        self._move = build_move_budget(kin.speed_limits, self._acc, cfg)
        self._poses, self._strikes = Memo(), Memo()

    def forget(self) -> None:
        """Drop the remembered results (they are exact, so this changes no plan, only its cost)."""
        self._poses.clear()
        self._strikes.clear()

    # --- inverse kinematics ------------------------------------------------------------------
    def compute_ik(self, robot: int, face_pos, normal, q_seed) -> tuple[np.ndarray, float]:
        """Joints (7,) [rad] putting `robot`'s face centre at `face_pos` [m] with normal `normal`.

        Returns the solution nearest `q_seed` in travel time among the converged ones (else the
        one with the least residual) and its residual ``sqrt(|dp|^2 + (angle_weight angle)^2)``
        [m]; with `ArmPlanConfig.two_sided` the back face may be the one placed.
        """
        check_robot(robot)
        face_pos, normal = _vector("face_pos", face_pos, 3), self._unit(normal)
        q_ref = _vector("q_seed", q_seed, NQ)
        best = compute_strike_poses(self.kin, robot, face_pos, normal, q_ref, cfg=self.cfg)[0]
        return best.q, best.residual

    @staticmethod
    def _unit(normal) -> np.ndarray:
        n = _vector("normal", normal, 3)
        norm = float(np.linalg.norm(n))
        if norm < 1e-6:
            raise ValueError(f"`normal` must be a non-zero vector, got {normal!r}")
        return n / norm

    # --- strikes -----------------------------------------------------------------------------
    def plan_strike(self, robot: int, q0, dq0, **strike) -> JointPlan | PlanFailure:
        """`plan_strike_steps` run to the end (raises its ``ValueError``): the plan, or why not."""
        return run_to_end(self.plan_strike_steps(robot, q0, dq0, **strike))

    def plan_strike_steps(
        self,
        robot: int,
        q0,
        dq0,
        *,
        now: float,
        t_hit: float,
        face_pos,
        normal,
        paddle_speed: float,
        ready_q=None,
    ) -> Generator[None, None, JointPlan | PlanFailure]:
        """Approach, contact at `t_hit`, follow-through and return to `ready_q` (default: ready),
        planned step by step: ``None`` is yielded after the inverse kinematics and after each
        strike pose that fails (a few ms each); the plan, or why there is none, is the
        generator's return value.

        At `t_hit` [s] the face centre is at `face_pos` [m], the face normal along `normal`, the
        paddle moving at ``paddle_speed * normal`` [m/s] without angular velocity.

        Raises:
            ValueError: unknown robot or non-finite input, at the call (before any step).
        """
        check_robot(robot)
        q0, dq0 = _vector("q0", q0, NQ), _vector("dq0", dq0, NQ)
        now, t_hit = _scalar("now", now), _scalar("t_hit", t_hit)
        face_pos, normal = _vector("face_pos", face_pos, 3), self._unit(normal)
        speed = _scalar("paddle_speed", paddle_speed)
        ready = self.kin.ready_q if ready_q is None else _vector("ready_q", ready_q, NQ)
        return self._strike_steps(robot, q0, dq0, now, t_hit, face_pos, normal, speed, ready)

    def _strike_steps(self, robot, q0, dq0, now, t_hit, face_pos, normal, speed, ready):
        cfg, kin = self.cfg, self.kin
        lead = t_hit - now
        if lead < cfg.min_lead_time:
            return PlanFailure(
                reason=f"too soon: contact in {lead * 1e3:.0f} ms < {cfg.min_lead_time * 1e3:.0f} ms"
            )
        dist = float(np.linalg.norm(face_pos - kin.shoulders[robot]))
        if dist > kin.reach:
            return PlanFailure(
                reason=f"out of reach: face {dist:.3f} m from the shoulder > reach {kin.reach:.3f} m"
            )
        failure = None
        # The inputs every pose's strike shares.
        shared = compute_memo_key(robot, q0, dq0, now, t_hit, normal, speed, ready)
        pose_key = compute_memo_key(robot, face_pos, normal, q0)
        for k, side in enumerate((1.0, -1.0) if cfg.two_sided else (1.0,)):
            if k:
                yield None  # The back face only when the front one cannot make the strike.
            poses = self._poses.get((*pose_key, side), self._compute_poses, robot, face_pos,
                                    normal, q0, side)  # fmt: skip
            for pose in [p for p in poses if p.converged][: cfg.max_candidates]:
                yield None
                q_hit = pose.q
                # The torque check depends on the gravity the kinematics has now (read after
                # the yield: a switch may come between two steps), too.
                key = (float(kin.arm_models[robot].gravity.linear[2]), *shared, q_hit.tobytes(),
                       side)  # fmt: skip
                args = (robot, q0, dq0, now, t_hit, q_hit, side, normal, speed, ready)
                result = self._strikes.get(key, self._strike_from_pose, *args)
                if isinstance(result, JointPlan):
                    return result
                failure = failure or result
        return failure or PlanFailure(
            reason="no joint pose puts the face there (inverse kinematics)"
        )

    def _compute_poses(self, robot, face_pos, normal, q0, side):
        poses = compute_strike_poses(self.kin, robot, face_pos, normal, q0, cfg=self.cfg,
                                     sides=(side,))  # fmt: skip
        for pose in poses:  # Remembered: no caller may change them.
            pose.q.flags.writeable = False
        return poses

    def _strike_from_pose(self, robot, q0, dq0, now, t_hit, q_hit, side, normal, speed, ready):
        lead = t_hit - now
        # A profile's peak speed is at least its mean (`compute_ramp_profile`'s cruise speed makes
        # the mean a weighted mean of the start, cruise and contact speeds): a joint whose mean
        # speed is over budget makes the pose too fast whatever the contact velocity.
        travel = q_hit - q0
        mean = np.abs(travel) / (lead * self._speed)
        j = int(np.argmax(mean))
        if mean[j] > 1.0 + 1e-9:
            need, limit = mean[j] * self._speed[j], self._speed[j]
            return PlanFailure(
                reason=f"too fast: joint {j + 1} speed {need:.2f} rad/s on average > "
                f"{limit:.2f} rad/s in {lead:.2f} s"
            )
        candidates = compute_contact_velocities(
            self.kin, robot, q_hit, side * normal, speed * normal, travel / lead,
            max_tilt_rate=self.cfg.max_tilt_rate, max_residual=self.cfg.max_vel_residual,
        )  # fmt: skip
        if not candidates:
            return PlanFailure(reason="singular strike pose")
        tried = []
        for dq_hit in candidates:
            profile = compute_ramp_profile(q0, dq0, q_hit, dq_hit, lead, self._speed, self._acc)
            tried.append((dq_hit, profile))
            if profile.ratio <= 1.0:
                break
        else:
            dq_hit, profile = min(tried, key=lambda x: x[1].ratio)
            dq_hit, profile = self._approach_velocity(robot, q0, dq0, q_hit, side * normal,
                                                      speed * normal, lead, dq_hit, profile)  # fmt: skip
        if profile.ratio > 1.0:
            j = int(np.argmax(np.maximum(profile.speed_ratio, profile.acc_ratio)))
            if profile.speed_ratio[j] >= profile.acc_ratio[j]:
                need = profile.speed_ratio[j] * self._speed[j]
                why = f"speed {need:.2f} rad/s > {self._speed[j]:.2f} rad/s"
            else:
                need = profile.acc_ratio[j] * self._acc[j]
                why = f"acceleration {need:.1f} rad/s^2 > {self._acc[j]:.1f} rad/s^2"
            return PlanFailure(reason=f"too fast: joint {j + 1} {why} in {lead:.2f} s")
        pieces = compute_ramp_pieces(q0, dq0, q_hit, dq_hit, profile)
        follow = compute_follow_through(q_hit, dq_hit, acc_limits=self._acc, lower=self._lo,
                                        upper=self._hi, cfg=self.cfg)  # fmt: skip
        if isinstance(follow, str):
            return PlanFailure(reason=follow)
        t_f, q_f = follow
        zero = np.zeros(NQ)
        pieces.append((t_f, compute_quintic(q_hit, dq_hit, zero, q_f, zero, zero, t_f)))
        move = self._move
        ret = compute_ramp_profile(
            q_f, zero, ready, zero, compute_move_time(q_f, zero, ready, move), move.speed, move.acc
        )
        pieces.extend(compute_ramp_pieces(q_f, zero, ready, zero, ret))
        plan = build_joint_plan(robot, now, pieces, t_hit=t_hit)
        why = compute_limit_violation(
            plan, self.kin, lower=self._lo, upper=self._hi, speed_margin=self.cfg.speed_margin,
            torque_margin=self.cfg.torque_margin, dt=self.cfg.check_dt,
        )  # fmt: skip
        return PlanFailure(reason=why) if why else plan

    def _approach_velocity(self, robot, q0, dq0, q_hit, normal, velocity, lead, dq_hit, profile):
        """The contact velocity minimising the approach's worst budget ratio for the ramps of
        `profile` (the best so far), re-profiled; repeated while it improves."""
        cfg = self.cfg
        if profile.ratio > cfg.approach_max_ratio:
            return dq_hit, profile
        for _ in range(cfg.approach_rounds):
            dq, _ = compute_approach_velocity(
                self.kin, robot, q_hit, normal, velocity, displacement=q_hit - q0, dq0=dq0,
                duration=lead, ramp_in=profile.ramp_in, ramp_out=profile.ramp_out,
                speed_max=self._speed, acc_max=self._acc, max_tilt_rate=cfg.max_tilt_rate,
            )  # fmt: skip
            new = compute_ramp_profile(q0, dq0, q_hit, dq, lead, self._speed, self._acc)
            if new.ratio >= profile.ratio:
                break
            dq_hit, profile = dq, new
            if profile.ratio <= 1.0:
                break
        return dq_hit, profile

    # --- moves -------------------------------------------------------------------------------
    def plan_move(
        self, robot: int, q0, dq0, *, now: float, q_goal, duration: float | None = None
    ) -> JointPlan:
        """A smooth move from (`q0`, `dq0`) at `now` [s] to rest at `q_goal` [rad].

        `duration` [s] defaults to the shortest one within the move budget
        (`ArmPlanConfig.move_speed_fraction`, `move_acc_fraction`); `q_goal` is clipped into the
        joint limits (with margin).
        """
        check_robot(robot)
        q0, dq0 = _vector("q0", q0, NQ), _vector("dq0", dq0, NQ)
        now = _scalar("now", now)
        q_goal = np.clip(_vector("q_goal", q_goal, NQ), self._lo, self._hi)
        move = self._move
        if duration is None:
            duration = compute_move_time(q0, dq0, q_goal, move)
        elif _scalar("duration", duration) <= 0:
            raise ValueError(f"`duration` must be > 0, got {duration!r}")
        profile = compute_ramp_profile(
            q0, dq0, q_goal, np.zeros(NQ), float(duration), move.speed, move.acc
        )
        return build_joint_plan(robot, now, compute_ramp_pieces(q0, dq0, q_goal, 0 * q0, profile))
