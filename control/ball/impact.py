"""Ball-on-face impact model (restitution, tangential retention, contact time), identified in MuJoCo.

MuJoCo contacts here are direct-mode springs (``solref = (-k, -b)``) that last several timesteps,
so a bounce is neither instantaneous nor exactly the configured restitution. In the face's frame
the model is, for a ball arriving with relative velocity ``v`` (normal part ``v_n n``, tangential
``v_t``) and spin ``w``:

    v_out = -e v_n n + v_t - a (v_t - r w x n),   a = 1 - c_t

(the tangential impulse is proportional to the slip velocity of the contact point), the ball leaving
the face `duration` after touching it, displaced along the face by ``slide * v_t * duration``.
`identify_impact_model` measures ``e``, ``c_t``, the duration and the slide by a simulated impact on a
copy of the arena geom, at a chosen sub-step phase: the outcome of a spring contact on a 1 ms grid
depends on where between two steps the contact begins (a sawtooth of about +-3 % in ``e``), so a
strike planned at a known phase uses the exact values of that phase.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from sim.arena import BALL


@dataclass(frozen=True, kw_only=True)
class ImpactModel:
    """Effective bounce of the ball on one kind of face (paddle, net)."""

    restitution: float
    """Normal coefficient of restitution ``e`` (exit over entry normal speed)."""
    tangential: float
    """Fraction ``c_t`` of the tangential velocity kept by a ball without spin."""
    duration: float
    """Time between touching the face and leaving it [s]."""
    slide: float = 1.0
    """Tangential distance travelled during the contact, as a fraction of ``v_t * duration``."""
    ball_radius: float
    """Ball radius, for the spin term [m]."""
    gravity_normal: float = 0.0
    """Fraction of ``g_n * duration`` (gravity's normal part) the ball gains during the contact."""
    gravity_tangential: float = 1.0
    """Fraction of ``g_t * duration`` (gravity's tangential part) the ball gains during the contact."""
    give: float = 0.0
    """How much a face on an arm gives way during the contact, as a fraction of the ball's normal
    velocity change (0 for the static face the model is identified on; see `compute_mirror_law`)."""

    def compute_exit_velocity(
        self, v_rel: np.ndarray, n: np.ndarray, angvel=None, g_vec=None
    ) -> np.ndarray:
        """Ball velocity after the impact, relative to the face, shape (3,) [m/s] (one row per
        row of `v_rel`).

        Args:
            v_rel: Ball velocity relative to the face before the impact, shape (3,) or (K, 3)
                [m/s].
            n: Unit face normal, pointing toward the ball.
            angvel: Ball spin [rad/s] (``None`` for none).
            g_vec: Gravity acting during the contact [m/s^2] (``None`` for none); the ballistic
                flight resumes at the exit, so this is the contact's share of it.
        """
        v_n = v_rel @ n  # A number, or one per row.
        v_t = v_rel - np.multiply.outer(v_n, n)
        slip = v_t
        if angvel is not None:
            slip = v_t - self.ball_radius * np.cross(angvel, n)
        v = np.multiply.outer(-self.restitution * v_n, n) + v_t - (1.0 - self.tangential) * slip
        if g_vec is not None:
            g_n = float(np.asarray(g_vec) @ n) * n
            v = v + self.duration * (
                self.gravity_normal * g_n + self.gravity_tangential * (g_vec - g_n)
            )
        return v


def _copy_face_geom(spec: mujoco.MjSpec, mj_model: mujoco.MjModel, geom: str) -> None:
    """Add to `spec` a static box whose top face at z = 0 has the contact parameters of `geom`."""
    g = mj_model.geom(geom)
    spec.worldbody.add_geom(
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[1.0, 1.0, 0.05],
        pos=[0, 0, -0.05],
        solref=list(g.solref),
        solimp=list(g.solimp),
        friction=list(g.friction),
        priority=int(g.priority[0]),
        condim=int(g.condim[0]),
        margin=float(g.margin[0]),
        gap=float(g.gap[0]),
        contype=0,
        conaffinity=1,
    )


def identify_impact_model(
    mj_model: mujoco.MjModel,
    geom: str,
    *,
    normal_speed: float = 4.0,
    tangential_speed: float = 1.0,
    phase: float = 0.5,
    gravity: float | None = None,
) -> ImpactModel:
    """Measure the `ImpactModel` of the ball on arena geom `geom` by a simulated impact.

    A ball with the arena ball's radius, mass and inertia hits a static face carrying `geom`'s
    solref, solimp, friction and priority, in a world with the arena's timestep and integrator and
    no gravity.

    Args:
        mj_model: The compiled arena.
        geom: Name of the face geom (e.g. a paddle, ``net/surface``).
        normal_speed: Impact speed along the normal [m/s].
        tangential_speed: Impact speed along the face [m/s].
        phase: Where the first contact step falls after the moment of touching, as a fraction of
            the timestep in (0, 1].
        gravity: Magnitude of the gravity whose share during the contact is measured [m/s^2];
            ``None``: that of ``mj_model.opt.gravity``, which must then be on.
    """
    if not 0.0 < phase <= 1.0:
        raise ValueError(f"`phase` must be in (0, 1], got {phase!r}")
    g = float(np.linalg.norm(mj_model.opt.gravity)) if gravity is None else float(gravity)
    if not g > 0.0:
        raise ValueError(
            f"`gravity` must be positive, got {g!r} (gravity is off in `mj_model`: pass the arena's)"
        )
    ball = mj_model.geom(BALL)
    r = float(ball.size[0])
    dt = float(mj_model.opt.timestep)
    spec = mujoco.MjSpec()
    spec.option.timestep = dt
    spec.option.integrator = mj_model.opt.integrator
    spec.option.cone = mj_model.opt.cone
    spec.option.gravity = [0.0, 0.0, 0.0]
    _copy_face_geom(spec, mj_model, geom)
    body = spec.worldbody.add_body()
    body.add_freejoint()
    ball_body = mj_model.body(BALL)
    body.add_geom(
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=[r, 0, 0],
        friction=list(ball.friction),
        priority=int(ball.priority[0]),
        mass=float(ball_body.mass[0]),
        contype=1,
        conaffinity=1,
    )
    model = spec.compile()
    run = dict(r=r, vn=normal_speed, vt=tangential_speed, phase=phase, geom=geom)
    base = _run_impact(model, gravity=(0.0, 0.0, 0.0), **run)
    v_normal = _run_impact(model, gravity=(0.0, 0.0, -g), **run).v_out
    v_tangent = _run_impact(model, gravity=(0.0, g, 0.0), **run).v_out
    return ImpactModel(
        restitution=base.restitution,
        tangential=base.tangential,
        duration=base.duration,
        slide=base.slide,
        ball_radius=r,
        gravity_normal=float((v_normal[2] - base.v_out[2]) / (-g * base.duration)),
        gravity_tangential=float((v_tangent[1] - base.v_out[1]) / (g * base.duration)),
    )


@dataclass(frozen=True, kw_only=True, eq=False)
class _ImpactRun:
    """What one simulated impact measured, at the instant the ball left the face."""

    restitution: float
    """Exit over entry normal speed."""
    tangential: float
    """Exit over entry tangential speed."""
    duration: float
    """Time between touching the face and leaving it [s]."""
    slide: float
    """Tangential distance travelled during the contact, as a fraction of ``v_t * duration``."""
    v_out: np.ndarray
    """Ball velocity at the exit, shape (3,) [m/s]."""


def _run_impact(model, *, r, vn, vt, phase, gravity, geom) -> _ImpactRun:
    """One impact of a ball of radius `r` [m] at normal speed `vn` and tangential speed `vt` [m/s],
    `gravity` [m/s^2] acting from the first step in contact."""
    model.opt.gravity[:] = 0.0
    data = mujoco.MjData(model)
    dt = model.opt.timestep
    # The ball touches the face (centre at height r) at t_c; the grid steps at 0, dt, 2 dt, ...
    steps_before = 10
    t_c = (steps_before - phase) * dt
    data.qpos[:3] = (0.0, 0.0, r + vn * t_c)
    data.qpos[3:7] = (1.0, 0.0, 0.0, 0.0)
    data.qvel[:3] = (vt, 0.0, -vn)
    touched = False
    for k in range(steps_before + 1000):
        if k == steps_before:  # Gravity acts from the first step in contact only.
            model.opt.gravity[:] = gravity
        mujoco.mj_step(model, data)
        if data.ncon:
            touched = True
        elif touched and data.qvel[2] > 0:
            break
    else:
        raise RuntimeError(f"the ball did not leave geom {geom!r} within 1 s")
    v_step = data.qvel[:3].copy()
    back = (data.qpos[2] - r) / v_step[2]  # Time since the ball's centre crossed z = r [s].
    duration = data.time - back - t_c
    x_exit = data.qpos[0] - v_step[0] * back
    v_out = v_step - np.asarray(gravity) * back
    model.opt.gravity[:] = 0.0
    return _ImpactRun(
        restitution=float(v_out[2] / vn),
        tangential=float(v_out[0] / vt),
        duration=float(duration),
        slide=float((x_exit - vt * t_c) / (vt * duration)),
        v_out=v_out,
    )
