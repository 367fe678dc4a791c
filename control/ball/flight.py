"""Ball flight prediction: closed-form ballistic arcs joined by bounces off the set.

MuJoCo integrates the free ball with semi-implicit Euler (``v += g dt; p += v dt``), whose grid
points lie exactly on the parabola ``p(t) = p0 + (v0 + g dt/2) t + g t^2/2``; using that form
(rather than the continuous one, 5 mm off after 1 s) makes the flight between contacts exact. The
ball touches something at the first grid point where it overlaps a geom, so contacts are found on
the grid. A contact is then either replayed in MuJoCo (`control.ball.net_replay.ContactReplay`: exact) or
modelled by an `ImpactModel` on the net (closed form: a few cm after 1 s, as the spring contact's
outcome depends on its phase within the timestep); without a replay a rim contact ends the path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from control.ball.impact import ImpactModel
from control.ball.net_replay import ContactReplay
from control.ball.path import Arc, Contact, FlightPath
from sim import ContactKind
from sim.config import ArenaConfig


@dataclass(frozen=True, kw_only=True)
class FlightConfig:
    """What the predictor knows of the world (the arena's numbers: see `build_flight_config`)."""

    gravity: float
    """Magnitude of gravity, along -z; 0 when gravity is off [m/s^2]."""
    timestep: float
    """Physics timestep [s]; 0 for the continuous-time parabola."""
    ball_radius: float
    """Ball radius [m]."""
    net_radius: float
    """Radius of the rim's centre line [m]."""
    net_height: float
    """Height of the net surface (and of the rim's centre line) [m]."""
    rim_radius: float
    """Radius of the rim tube [m]."""
    leg_splay: float
    """A leg's foot is this many times farther from the net's axis than its top [1]."""
    near_margin: float = 0.01
    """Extra distance at which the ball counts as near the set, to catch every contact [m]."""
    horizon: float = 1.5
    """Default prediction horizon [s]."""

    @property
    def g_vec(self) -> np.ndarray:
        """Gravity vector, shape (3,) [m/s^2]."""
        return np.array([0.0, 0.0, -self.gravity])

    @property
    def surface_radius(self) -> float:
        """Radius of the net surface, inside the rim [m]."""
        return self.net_radius - self.rim_radius


def build_flight_config(cfg: ArenaConfig, *, gravity_on: bool = True, **overrides) -> FlightConfig:
    """The `FlightConfig` of arena `cfg` with gravity on or off (`overrides`: fields to replace)."""
    values: dict = dict(
        gravity=cfg.gravity if gravity_on else 0.0,
        timestep=cfg.timestep,
        ball_radius=cfg.ball.radius,
        net_radius=cfg.net.radius,
        net_height=cfg.net.height,
        rim_radius=cfg.net.rim_radius,
        leg_splay=cfg.net.leg_splay,
    )
    values.update(overrides)
    return FlightConfig(**values)


def compute_near_set(cfg: FlightConfig, pos: np.ndarray, margin: float | None = None) -> np.ndarray:
    """Whether ball centres `pos` (shape (..., 3)) are within `margin` of touching the net, rim,
    legs or ground (``cfg.near_margin`` when ``None``)."""
    pos = np.asarray(pos)
    r, m = cfg.ball_radius, cfg.near_margin if margin is None else margin
    rho = np.hypot(pos[..., 0], pos[..., 1])
    dz = pos[..., 2] - cfg.net_height
    net = (rho < cfg.surface_radius + r + m) & (dz < r + m) & (dz > -0.05 - r)
    rim = np.hypot(rho - cfg.net_radius, dz) < cfg.rim_radius + r + m
    legs = (
        (rho > cfg.net_radius - r - m)
        & (rho < cfg.leg_splay * cfg.net_radius + r + m)
        & (dz < r + m)
    )
    ground = pos[..., 2] < r + m
    return net | rim | legs | ground


def is_near_point(cfg: FlightConfig, pos) -> bool:
    """`compute_near_set` of one ball centre `pos` (3,) [m] with the default margin: the same
    arithmetic on scalars (the same answer), without the array passes."""
    x, y, z = float(pos[0]), float(pos[1]), float(pos[2])
    r, m = cfg.ball_radius, cfg.near_margin
    if z < r + m:
        return True
    rho = np.hypot(x, y)
    dz = z - cfg.net_height
    if dz < r + m and (
        (rho < cfg.surface_radius + r + m and dz > -0.05 - r)
        or (cfg.net_radius - r - m < rho < cfg.leg_splay * cfg.net_radius + r + m)
    ):
        return True
    return bool(np.hypot(rho - cfg.net_radius, dz) < cfg.rim_radius + r + m)


def _xyz(p) -> tuple[float, float, float]:
    return float(p[0]), float(p[1]), float(p[2])


def _arc(cfg: FlightConfig, t0: float, t1: float, pos, vel, angvel) -> Arc:
    return Arc(
        t0=t0,
        t1=t1,
        pos=np.array(pos, dtype=float),
        vel=np.array(vel, dtype=float),
        angvel=np.array(angvel, dtype=float),
        g=cfg.g_vec,
        dt=cfg.timestep,
    )


def _model_bounce(cfg: FlightConfig, net: ImpactModel, arc: Arc, t_hi: float):
    """Closed-form net bounce: continuous touch time in ``(arc.t0, t_hi]``, exit state, or None."""
    z_touch = cfg.net_height + cfg.ball_radius
    u, p0, g = arc.u, arc.pos, cfg.gravity
    a, b, c = -0.5 * g, u[2], p0[2] - z_touch
    if abs(a) < 1e-12:
        s = -c / b if b < 0 else math.inf
    else:
        disc = b * b - 4 * a * c
        s = (-b - math.sqrt(disc)) / (2 * a) if disc >= 0 else math.inf
    t_touch = arc.t0 + s
    if not (arc.t0 <= t_touch <= t_hi + 1e-9):
        return None
    p = arc.position(t_touch)
    if math.hypot(p[0], p[1]) > cfg.surface_radius:
        return None
    n = np.array([0.0, 0.0, 1.0])
    v_in = arc.velocity(t_touch) + 0.5 * cfg.timestep * arc.g  # Continuous velocity at the touch.
    v_out = net.compute_exit_velocity(v_in, n, arc.angvel, arc.g)
    v_t = v_in - (v_in @ n) * n
    p_exit = p + net.slide * net.duration * v_t
    p_exit[2] = z_touch
    v_grid = v_out - 0.5 * cfg.timestep * arc.g
    return t_touch, p_exit, v_grid, t_touch + net.duration


def compute_flight(
    pos,
    vel,
    angvel=(0.0, 0.0, 0.0),
    *,
    cfg: FlightConfig,
    t0: float = 0.0,
    horizon: float | None = None,
    replay: ContactReplay | None = None,
    net: ImpactModel | None = None,
    max_contacts: int = 8,
) -> FlightPath:
    """Predict the ball's path from its state at time `t0` (a physics step boundary).

    Args:
        pos: Ball centre, shape (3,) [m].
        vel: Ball velocity, shape (3,) [m/s].
        angvel: Ball spin, shape (3,) [rad/s].
        cfg: The world as the predictor knows it.
        t0: Time of the state [s].
        horizon: How far to predict [s] (``cfg.horizon`` when ``None``).
        replay: Contact replay (exact contacts with net, rim and legs); ``None`` for the
            closed-form net model.
        net: Net impact model, used when `replay` is ``None`` (a path without either ends at the
            first contact).
        max_contacts: Contacts after which the ball is taken as settled.

    Returns:
        The path; ``end == "invalid"`` with a reason for a non-finite state (never raises).
    """
    try:
        pos, vel, angvel = (np.asarray(x, dtype=float).reshape(3) for x in (pos, vel, angvel))
    except (TypeError, ValueError) as err:
        return FlightPath(end="invalid", reason=f"ball state is not three numbers each: {err}")
    if not (np.isfinite(pos).all() and np.isfinite(vel).all() and np.isfinite(angvel).all()):
        return FlightPath(
            end="invalid", reason=f"ball state not finite: pos={pos}, vel={vel}, angvel={angvel}"
        )
    horizon = cfg.horizon if horizon is None else horizon
    dt = cfg.timestep if cfg.timestep > 0 else 1e-3
    t_end = t0 + horizon
    arcs: list[Arc] = []
    contacts: list[Contact] = []
    t, end = t0, "horizon"
    while t < t_end - 1e-12:
        arc = _arc(cfg, t, t_end, pos, vel, angvel)
        n = max(1, math.ceil((t_end - t) / dt - 1e-9))
        grid = arc.position(t + dt * np.arange(1, n + 1))
        near = np.flatnonzero(compute_near_set(cfg, grid))
        if near.size == 0:
            arcs.append(arc)
            break
        k = int(near[0])  # grid[k] is step k + 1 after t.
        if len(contacts) >= max_contacts:
            arcs.append(_arc(cfg, t, t + dt * (k + 1), pos, vel, angvel))
            end = "settled"
            break
        if replay is not None:
            t_start = t + dt * k
            arcs.append(_arc(cfg, t, t_start, pos, vel, angvel))
            p_start, v_start = arc.position(t_start), arc.velocity(t_start)
            result = replay.replay(
                p_start,
                v_start,
                angvel,
                until=lambda p: not is_near_point(cfg, p),
                max_steps=max(1, round((t_end - t_start) / dt)),
            )
            for c in result.contacts:
                contacts.append(Contact(time=t_start + c.step * dt, kind=c.kind, pos=_xyz(c.pos)))
            t_next = t_start + result.steps * dt
            if any(c.kind is ContactKind.GROUND for c in result.contacts):
                arcs.append(_arc(cfg, t_start, t_next, p_start, v_start, angvel))
                end = "ground"
                break
            t, pos, vel, angvel = t_next, result.pos, result.vel, result.angvel
            if t >= t_end - 1e-12:  # The horizon fell inside the contact: end on its last state.
                arcs.append(_arc(cfg, t, t, pos, vel, angvel))
                break
            continue
        touching = np.flatnonzero(compute_near_set(cfg, grid, margin=0.0))
        k = int(touching[0]) if touching.size else n - 1
        bounce = _model_bounce(cfg, net, arc, t + dt * (k + 1)) if net is not None else None
        if bounce is None:
            t_stop = t + dt * (k + 1)
            arcs.append(_arc(cfg, t, t_stop, pos, vel, angvel))
            p = grid[k]
            kind = (
                ContactKind.GROUND if p[2] < cfg.ball_radius + cfg.near_margin else ContactKind.RIM
            )
            contacts.append(Contact(time=t_stop, kind=kind, pos=_xyz(p)))
            end = kind.name.lower()
            break
        t_touch, p_exit, v_exit, t_exit = bounce
        arcs.append(_arc(cfg, t, t_touch, pos, vel, angvel))
        contacts.append(
            Contact(
                time=t_touch,
                kind=ContactKind.NET,
                pos=_xyz(arc.position(t_touch)),
            )
        )
        t, pos, vel = t_exit, p_exit, v_exit
        # Leave the near zone analytically before looking for the next contact.
        out = _arc(cfg, t, t_end, pos, vel, angvel)
        steps = np.arange(1, max(2, math.ceil((t_end - t) / dt)))
        away = np.flatnonzero(~compute_near_set(cfg, out.position(t + dt * steps)))
        if away.size == 0:
            arcs.append(out)
            end = "settled"
            break
        t_away = t + dt * steps[away[0]]
        arcs.append(_arc(cfg, t, t_away, pos, vel, angvel))
        pos, vel, t = out.position(t_away), out.velocity(t_away), t_away
    if arcs:
        last = arcs[-1]
        arcs[-1] = _arc(cfg, last.t0, min(last.t1, t_end), last.pos, last.vel, last.angvel)
    return FlightPath(arcs=tuple(arcs), contacts=tuple(contacts), end=end)
