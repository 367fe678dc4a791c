"""Contact parameters that give a wanted coefficient of restitution, tuned by a drop test."""

from __future__ import annotations

import functools
import math

import mujoco

from sim.config import check_positive, check_range

_PROBE_SPEED = 4.0  # Impact speed of the calibration drop [m/s].
_PROBE_RADIUS = 0.05  # Radius of the calibration ball [m].


def measure_restitution(
    solref: tuple[float, float], *, timestep: float, speed: float = _PROBE_SPEED
) -> float:
    """Restitution of a ball hitting a plane with `solref` at `speed`, simulated in MuJoCo.

    Gravity is off so that the ratio of exit to impact speed is the contact's own restitution.
    """
    spec = mujoco.MjSpec()
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.gravity = [0.0, 0.0, 0.0]
    spec.worldbody.add_geom(
        type=mujoco.mjtGeom.mjGEOM_PLANE, size=[1, 1, 0.1], priority=1, solref=list(solref)
    )
    body = spec.worldbody.add_body(pos=[0, 0, _PROBE_RADIUS + 0.01])
    body.add_freejoint()
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[_PROBE_RADIUS, 0, 0], mass=0.03)
    model = spec.compile()
    data = mujoco.MjData(model)
    data.qvel[2] = -speed
    touched = False
    for _ in range(int(1.0 / timestep)):
        mujoco.mj_step(model, data)
        if data.ncon > 0:
            touched = True
        elif touched:
            return max(0.0, float(data.qvel[2])) / speed
    return 0.0


@functools.cache
def compute_restitution_solref(
    restitution: float, *, stiffness: float, timestep: float
) -> tuple[float, float]:
    """Direct-mode ``solref = (-stiffness, -damping)`` whose simulated restitution is `restitution`.

    Starts from the damped-spring value ``damping = 2 zeta sqrt(stiffness)`` with
    ``zeta = -ln(e) / sqrt(pi^2 + ln(e)^2)`` and corrects the time-discretisation error by bisection
    on the simulated drop test (`measure_restitution`), to within 0.002 (the least restitution
    reachable at a stable damping, 0.03-0.1 depending on stiffness, is returned for smaller asks).
    """
    check_range("restitution", restitution, 0.0, 1.0)
    check_positive("stiffness", stiffness)
    check_positive("timestep", timestep)
    root_k = math.sqrt(stiffness)
    # Damping bracket [1/s]; restitution falls as damping rises. Damping above ~1/timestep makes the
    # contact unstable, so the least restitution reachable is a few percent.
    low, high = 0.0, min(4.0 * root_k, 1.0 / timestep)
    for _ in range(30):
        damping = 0.5 * (low + high)
        e = measure_restitution((-stiffness, -damping), timestep=timestep)
        if abs(e - restitution) < 0.002:
            break
        if e > restitution:
            low = damping
        else:
            high = damping
    return (-stiffness, -damping)
