"""The owner of MjModel/MjData: steps substeps, reports contact events, snapshots and restores."""

from __future__ import annotations

import math
from collections.abc import Callable

import mujoco
import numpy as np

from sim.arena import BALL, READY_KEY, build_mj_model
from sim.config import ArenaConfig
from sim.constants import ARM_JOINTS, NUM_ROBOTS, check_robot, robot_prefix
from sim.contacts import ContactEvent, ContactTracker
from sim.physics_records import Observation, PhysicsSnapshot, StepResult, compute_diverged
from sim.servos import JointServos, block_view

_STATE = mujoco.mjtState.mjSTATE_INTEGRATION
_BAD_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQACC,
)
_BAD = slice(min(map(int, _BAD_WARNINGS)), max(map(int, _BAD_WARNINGS)) + 1)
assert _BAD.stop - _BAD.start == len(_BAD_WARNINGS), "the bad-state warnings are consecutive"


def is_all_finite(values: np.ndarray) -> bool:
    """Whether every entry of the 1-D array `values` is finite.

    One dot product: a NaN or an infinity makes ``values @ values`` non-finite; only then (or when
    squares of huge finite values overflow it) are the entries checked one by one.
    """
    return math.isfinite(values.dot(values)) or bool(np.isfinite(values).all())


class Physics:
    """Owns the arena's MjModel and MjData; the only writer of MjData.

    Indices are resolved by name once: `qpos_idx`, `dof_idx` and `act_idx` are (4, 7) integer arrays
    of each arm's joint positions, velocities and actuators.
    """

    def __init__(self, cfg: ArenaConfig | None = None) -> None:
        self.cfg = cfg or ArenaConfig()
        self.model = build_mj_model(self.cfg)
        self.data = mujoco.MjData(self.model)
        m = self.model
        joints = [[m.joint(f"{robot_prefix(r)}{j}") for j in ARM_JOINTS] for r in range(NUM_ROBOTS)]
        self.qpos_idx = np.array([[j.qposadr[0] for j in row] for row in joints])
        self.dof_idx = np.array([[j.dofadr[0] for j in row] for row in joints])
        self.act_idx = np.array(
            [
                [m.actuator(f"{robot_prefix(r)}{j}").id for j in ARM_JOINTS]
                for r in range(NUM_ROBOTS)
            ]
        )
        self.servos = JointServos(m, self.data, self.cfg)
        """The arms' joint servos (off unless a driver engages them)."""
        ball = m.joint(BALL)
        self._ball_qpos = int(ball.qposadr[0])
        self._ball_dof = int(ball.dofadr[0])
        self._tracker = ContactTracker(m)
        self._state_size = mujoco.mj_stateSize(m, _STATE)
        self._gravity_on = True
        self._pose_data = mujoco.MjData(m)  # Scratch for `body_poses`; never stepped.
        # Views of MjData's arrays (never reallocated); None if an arm's entries are scattered.
        d = self.data
        self._ctrl_view = block_view(d.ctrl, self.act_idx)
        self._q_view = block_view(d.qpos, self.qpos_idx)
        self._dq_view = block_view(d.qvel, self.dof_idx)
        self._warnings, self._warning_info = d.warning.number, d.warning.lastinfo
        self._qpos, self._qvel = d.qpos, d.qvel
        a, v = self._ball_qpos, self._ball_dof
        self._ball_pos = d.qpos[a : a + 3]
        self._ball_lin_vel, self._ball_ang_vel = d.qvel[v : v + 3], d.qvel[v + 3 : v + 6]
        self._max_speed_sq = (0.999 * self.cfg.max_ball_speed) ** 2
        self._steps_per_s = 1.0 / self.model.opt.timestep
        self._run_state = np.empty(self._state_size)  # Scratch of `_step_untouched`.
        self._quiet: dict[int, StepResult] = {}  # The (immutable) result of n eventless substeps.
        self.reset()

    # --- state -------------------------------------------------------------------------------
    def reset(self) -> None:
        """Arms at the ready pose, ball resting above the net, time 0, gravity on."""
        mujoco.mj_resetDataKeyframe(self.model, self.data, self.model.key(READY_KEY).id)
        self.set_gravity(True)
        self._tracker.active = frozenset()
        mujoco.mj_forward(self.model, self.data)

    @property
    def time(self) -> float:
        """Simulation time [s]."""
        return float(self.data.time)

    @property
    def gravity_on(self) -> bool:
        """Whether gravity is on."""
        return self._gravity_on

    def set_gravity(self, on: bool) -> None:
        """Switch gravity on or off; takes effect at the next substep."""
        self._gravity_on = bool(on)
        self.model.opt.gravity[:] = (0.0, 0.0, -self.cfg.gravity if on else 0.0)

    def ball_pos(self) -> np.ndarray:
        """Ball centre, world frame, shape (3,) [m]."""
        return self._ball_pos.copy()

    def ball_vel(self) -> np.ndarray:
        """Ball linear velocity, world frame, shape (3,) [m/s]."""
        return self._ball_lin_vel.copy()

    def ball_angvel(self) -> np.ndarray:
        """Ball angular velocity, world frame, shape (3,) [rad/s]."""
        return self._ball_ang_vel.copy()

    def body_poses(self) -> tuple[np.ndarray, np.ndarray]:
        """Every body's pose at the current state, world frame: positions (nbody, 3) [m] and
        quaternions (nbody, 4) ``wxyz`` (copies; body 0 is the world).

        After a step, MjData's own ``xpos`` still holds the poses computed before integration
        (one substep old); these are computed from the current ``qpos`` in a scratch MjData, so
        the simulation itself is untouched.
        """
        scratch = self._pose_data
        scratch.qpos[:] = self.data.qpos
        mujoco.mj_kinematics(self.model, scratch)
        return scratch.xpos.copy(), scratch.xquat.copy()

    def observe(self) -> Observation:
        """The current ball and arm state, copied."""
        d = self.data
        return Observation(
            time=float(d.time),
            ball_pos=self.ball_pos(),
            ball_vel=self.ball_vel(),
            ball_angvel=self.ball_angvel(),
            arm_q=d.qpos[self.qpos_idx] if self._q_view is None else self._q_view.copy(),
            arm_dq=d.qvel[self.dof_idx] if self._dq_view is None else self._dq_view.copy(),
        )

    def copy_arm_state(self, q: np.ndarray, dq: np.ndarray) -> None:
        """Copy the arms' joint positions [rad] and speeds [rad/s] into `q` and `dq`, each (4, 7)."""
        if self._q_view is None or self._dq_view is None:
            np.take(self.data.qpos, self.qpos_idx, out=q)
            np.take(self.data.qvel, self.dof_idx, out=dq)
        else:
            q[...] = self._q_view
            dq[...] = self._dq_view

    def set_ball(self, pos, vel=(0.0, 0.0, 0.0), angvel=(0.0, 0.0, 0.0)) -> None:
        """Place the ball at `pos` [m] with velocity `vel` [m/s] and spin `angvel` [rad/s]."""
        pos, vel, angvel = (np.asarray(x, dtype=float).reshape(3) for x in (pos, vel, angvel))
        if not (np.isfinite(pos).all() and np.isfinite(vel).all() and np.isfinite(angvel).all()):
            raise ValueError(
                f"ball state must be finite, got pos={pos}, vel={vel}, angvel={angvel}"
            )
        a, d = self._ball_qpos, self._ball_dof
        self.data.qpos[a : a + 3] = pos
        self.data.qpos[a + 3 : a + 7] = (1.0, 0.0, 0.0, 0.0)
        self.data.qvel[d : d + 3] = vel
        self.data.qvel[d + 3 : d + 6] = angvel
        mujoco.mj_forward(self.model, self.data)

    def set_arm_q(self, robot: int, q) -> None:
        """Place `robot`'s arm at joint positions `q` [rad] at rest."""
        q = np.asarray(q, dtype=float).reshape(7)
        if not np.isfinite(q).all():
            raise ValueError(f"joint positions must be finite, got {q}")
        self.data.qpos[self.qpos_idx[check_robot(robot)]] = q
        self.data.qvel[self.dof_idx[robot]] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def set_torques(self, tau: np.ndarray) -> None:
        """Joint torques of all arms, shape (4, 7) [N m]; MuJoCo clamps each joint to its limit."""
        self.data.ctrl[self.act_idx] = tau

    # --- stepping ----------------------------------------------------------------------------
    def step(
        self,
        n: int = 1,
        control: Callable[[], np.ndarray] | None = None,
        *,
        period: int = 1,
        until_event: bool = False,
        halt: Callable[[], bool] | None = None,
        track: bool = True,
    ) -> StepResult:
        """Advance `n` substeps; never raises on a physics blow-up.

        After every substep the state is checked (MuJoCo's bad-state warnings, non-finite
        positions or speeds, a ball over `ArenaConfig.max_ball_speed`): the first bad one ends
        the call, its result `diverged`. A run of substeps without control in which the ball
        touches nothing is taken in one MuJoCo call (`_step_untouched`), the same bit for bit.

        Args:
            n: Substeps to take.
            control: Called on every substep whose index (time / timestep) is a multiple of
                `period` (every substep by default), after MuJoCo has computed the current state's
                kinematics and bias forces (``mj_step1``) and before integration (``mj_step2``);
                returns the arms' joint torques, shape (4, 7) [N m], held until the next such
                substep (without `control` the current ones are held). Controllers that read
                MjData must be run this way, so that what they see depends only on the state
                (the held torques are part of it: restore-and-replay stays exact).
            period: The control's period in substeps (a controller slower than the physics).
            until_event: Stop after the first substep that produced contact events (so that
                the caller can act on them at once: `StepResult.substeps` says how many ran).
            halt: Called after each substep that ran `control`; ``True`` ends the call there
                (a controller that failed, for instance).
            track: Classify the ball's contacts into events. ``False`` (a stretch whose contacts
                nobody reads, a dead ball's): no events; every run of substeps without control
                is taken in one MuJoCo call, contacts or not, and checked at its end (a blow-up
                inside it is found there); the contact bookkeeping is brought up to date at the
                end of the call. The state is the same as with tracking, bit for bit.
        """
        m, d = self.model, self.data
        warnings = self._warnings[_BAD]  # A view: the counters of MuJoCo's bad-state warnings.
        before = warnings.tobytes()
        events: list[ContactEvent] = []
        update = self._tracker.update
        ctrl = self._ctrl_view
        step, step1, step2 = mujoco.mj_step, mujoco.mj_step1, mujoco.mj_step2
        check = self._check_state
        index = round(d.time * self._steps_per_s)  # The substep's index (its time / timestep).
        halted = False
        tracker = self._tracker
        k = solo = 0  # Before substep `solo`, no run is stepped in one call (one just failed).
        while k < n:
            plain = control is None or (index + k) % period
            if plain and not track:
                run = n - k if control is None else min(n - k, period - (index + k) % period)
                step(m, d, run)
                k += run
                why = check(warnings, before)
                if why is not None:
                    return compute_diverged(events, k - 1, why)
                continue
            if plain and k >= solo and not tracker.active:
                quiet = n - k if control is None else min(n - k, period - (index + k) % period)
                if quiet > 1:
                    if self._step_untouched(quiet):
                        k += quiet
                        continue
                    solo = k + quiet
            t = d.time  # Contacts and poses after the step are those of the state at `t`.
            if plain or control is None:
                step(m, d)
            else:
                step1(m, d)
                if ctrl is None:
                    d.ctrl[self.act_idx] = control()
                else:
                    ctrl[...] = control()
                step2(m, d)
                halted = halt is not None and halt()  # The checks below still come first.
            if track:
                update(d, events, t)
            why = check(warnings, before)
            if why is not None:
                return compute_diverged(events, k, why)
            k += 1
            if until_event and events:  # The first substep with events (none before it).
                return StepResult(events=tuple(events), substeps=k)
            if halted:
                return StepResult(events=tuple(events), substeps=k)
        if not track:
            tracker.update(d, [], d.time)  # The contacts of the last substep, no events.
        if events:
            return StepResult(events=tuple(events), substeps=n)
        return self._quiet.get(n) or self._quiet.setdefault(n, StepResult(events=(), substeps=n))

    def _check_state(self, warnings: np.ndarray, before: bytes) -> str | None:
        """Why the state is bad (`step`'s checks), or ``None``; `before`: the bad-state warning
        counters' bytes at the start."""
        if warnings.tobytes() != before:
            return "MuJoCo reported NaN or unstable state"
        if not (is_all_finite(self._qpos) and is_all_finite(self._qvel)):
            return "non-finite state"
        vel = self._ball_lin_vel
        if vel.dot(vel) > self._max_speed_sq:  # Near or over the limit: the exact test.
            speed = float(np.linalg.norm(vel))
            if speed > self.cfg.max_ball_speed:
                return f"ball speed {speed:.1f} m/s"
        return None

    def _step_untouched(self, n: int) -> bool:
        """Take `n` substeps without control in one MuJoCo call, when that changes nothing.

        The call counts as taken when no substep found any contact (MuJoCo's ``maxuse_con``, the
        largest contact count since it was zeroed, stays 0), no bad-state warning was issued,
        the state is finite and the ball is below `ArenaConfig.max_ball_speed` at both ends (in
        free flight under gravity alone, its speed squared is convex in time: the ends bound
        it). The per-substep checks of `step` would then have found nothing either, with the
        ball out of contact before and after: no events. Otherwise the state before the call
        (warning counters included) is put back and ``False`` returned, and `step` takes these
        substeps one by one. ``mj_step`` with ``nstep`` runs the same steps in C, so either way
        the result is the same bit for bit.
        """
        m, d, vel = self.model, self.data, self._ball_lin_vel
        if vel.dot(vel) > self._max_speed_sq:
            return False
        state, warnings, lastinfo = self._run_state, self._warnings, self._warning_info
        mujoco.mj_getState(m, d, state, _STATE)
        warned, info = warnings.tobytes(), lastinfo.tobytes()
        peak, d.maxuse_con = d.maxuse_con, 0
        mujoco.mj_step(m, d, n)
        touched, d.maxuse_con = d.maxuse_con, max(peak, d.maxuse_con)
        if (
            not touched
            and warnings.tobytes() == warned
            and is_all_finite(self._qpos)
            and is_all_finite(self._qvel)
            and vel.dot(vel) <= self._max_speed_sq
        ):
            return True
        mujoco.mj_setState(m, d, state, _STATE)
        warnings[...] = np.frombuffer(warned, dtype=warnings.dtype)
        lastinfo[...] = np.frombuffer(info, dtype=lastinfo.dtype)
        return False

    # --- snapshots ---------------------------------------------------------------------------
    def snapshot(self) -> PhysicsSnapshot:
        """Copy of the full state; restoring it and applying the same controls replays bit for bit."""
        state = np.empty(self._state_size)
        mujoco.mj_getState(self.model, self.data, state, _STATE)
        state.flags.writeable = False
        return PhysicsSnapshot(
            state=state, gravity_on=self._gravity_on, active_contacts=self._tracker.active
        )

    def restore(self, snap: PhysicsSnapshot) -> None:
        """Make `snap` the current state (including gravity and contact bookkeeping)."""
        if snap.state.shape != (self._state_size,):
            raise ValueError(
                f"snapshot has {snap.state.size} values, this model needs {self._state_size}"
            )
        mujoco.mj_resetData(self.model, self.data)
        mujoco.mj_setState(self.model, self.data, snap.state, _STATE)
        self.set_gravity(snap.gravity_on)
        self._tracker.active = snap.active_contacts
        mujoco.mj_forward(self.model, self.data)
