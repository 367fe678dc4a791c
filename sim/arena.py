"""Build the Spikeball arena as an MjSpec: ground, net, four Pandas with paddles, the ball."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from sim.config import ArenaConfig
from sim.constants import ARM_JOINTS, NUM_ROBOTS, robot_prefix
from sim.panda import FLANGE_OFFSET, build_panda_spec
from sim.restitution import compute_restitution_solref

BALL = "ball"
GROUND = "ground"
NET_SURFACE = "net/surface"
READY_KEY = "ready"
SERVO_Q = "/servo_q"
"""Name suffix of a joint's position servo (its activation is the reference position)."""
SERVO_DQ = "/servo_dq"
"""Name suffix of a joint's velocity servo (its activation is the reference speed)."""
SERVO_GROUP = 1
"""Actuator group of the servos (disabled in the model until `sim.servos.JointServos.engage`)."""

# Paddle frame in link7: z (the face normal) along link7's (cos -45deg, sin -45deg, 0), the
# direction the Panda hand faces, and x along link7's z (the flange axis, from handle to tip).
PADDLE_IN_LINK7_WXYZ = (
    0.2705980500730985,
    0.6532814824381882,
    -0.2705980500730985,
    0.6532814824381882,
)

# Collision filter: the ball collides with everything; nothing else collides with anything.
_BALL_BITS = (1, 1)  # (contype, conaffinity).
_OTHER_BITS = (0, 1)


def compute_yaw_wxyz(yaw: float) -> np.ndarray:
    """Quaternion (w, x, y, z) of a rotation by `yaw` about the world z axis [rad]."""
    return np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


def rim_geom_name(k: int) -> str:
    """Name of the `k`-th rim capsule."""
    return f"net/rim{k}"


def paddle_geom_name(robot: int) -> str:
    """Name of `robot`'s paddle disk geom."""
    return f"{robot_prefix(robot)}paddle"


def paddle_site_name(robot: int) -> str:
    """Name of the site at the centre of `robot`'s striking face; its z axis is the face normal."""
    return f"{robot_prefix(robot)}paddle_face"


def _set_bits(geom: mujoco.MjsGeom, bits: tuple[int, int]) -> None:
    geom.contype, geom.conaffinity = bits


def _add_net(spec: mujoco.MjSpec, cfg: ArenaConfig) -> None:
    net = cfg.net
    solref = compute_restitution_solref(
        net.restitution, stiffness=net.stiffness, timestep=cfg.timestep
    )
    body = spec.worldbody.add_body(name="net")
    surface = body.add_geom(
        name=NET_SURFACE,
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[net.radius - net.rim_radius, net.thickness / 2, 0],
        pos=[0, 0, net.height - net.thickness / 2],
        rgba=[0.1, 0.1, 0.1, 1],
    )
    rims = []
    for k in range(net.rim_segments):
        a0 = 2 * math.pi * k / net.rim_segments
        a1 = 2 * math.pi * (k + 1) / net.rim_segments
        rims.append(
            body.add_geom(
                name=rim_geom_name(k),
                type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                size=[net.rim_radius, 0, 0],
                fromto=[
                    net.radius * math.cos(a0),
                    net.radius * math.sin(a0),
                    net.height,
                    net.radius * math.cos(a1),
                    net.radius * math.sin(a1),
                    net.height,
                ],  # fmt: skip
                rgba=[0.95, 0.8, 0.1, 1],
            )
        )
    for geom in [surface, *rims]:
        geom.solref = list(solref)
        geom.priority = 1
        geom.friction = cfg.contact_friction
        _set_bits(geom, _OTHER_BITS)
    for k in range(net.legs):
        a = 2 * math.pi * (k + 0.5) / net.legs
        x, y = net.radius * math.cos(a), net.radius * math.sin(a)
        leg = body.add_geom(
            name=f"net/leg{k}",
            type=mujoco.mjtGeom.mjGEOM_CAPSULE,
            size=[net.leg_radius, 0, 0],
            fromto=[
                x,
                y,
                net.height - net.rim_radius,
                net.leg_splay * x,
                net.leg_splay * y,
                net.leg_radius,
            ],
            rgba=[0.2, 0.2, 0.2, 1],
        )
        _set_bits(leg, _OTHER_BITS)


def _add_arm(spec: mujoco.MjSpec, cfg: ArenaConfig, robot: int) -> None:
    prefix = robot_prefix(robot)
    panda = build_panda_spec(armature=cfg.armature, torque_limits=cfg.torque_limits)
    x, y = cfg.bases[robot]
    frame = spec.worldbody.add_frame(pos=[x, y, 0.0], quat=compute_yaw_wxyz(cfg.base_yaw(robot)))
    frame.attach_body(panda.worldbody.first_body(), prefix, "")
    paddle_cfg = cfg.paddle
    paddle = spec.body(f"{prefix}panda_link7").add_body(
        name=f"{prefix}paddle",
        pos=[0, 0, FLANGE_OFFSET + paddle_cfg.handle + paddle_cfg.radius],
        quat=PADDLE_IN_LINK7_WXYZ,
    )
    solref = compute_restitution_solref(
        paddle_cfg.restitution, stiffness=paddle_cfg.stiffness, timestep=cfg.timestep
    )
    paddle.add_geom(
        name=paddle_geom_name(robot),
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[paddle_cfg.radius, paddle_cfg.thickness / 2, 0],
        mass=paddle_cfg.mass,
        solref=list(solref),
        priority=1,
        friction=cfg.contact_friction,
        rgba=[0.85, 0.2, 0.2, 1] if robot in (0, 3) else [0.2, 0.35, 0.9, 1],
    )
    paddle.add_site(name=paddle_site_name(robot), pos=[0, 0, paddle_cfg.thickness / 2])
    for joint_name in ARM_JOINTS:  # Torque motors; each joint clamps its sum (`sim.panda`).
        spec.add_actuator(
            name=f"{prefix}{joint_name}",
            target=f"{prefix}{joint_name}",
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            ctrllimited=mujoco.mjtLimited.mjLIMITED_FALSE,
        )


def _add_servos(spec: mujoco.MjSpec, cfg: ArenaConfig) -> None:
    """Every arm joint's position servo, then every velocity servo (each a contiguous block of
    actuators and of activations, robot by robot): force ``gain (act - bias state)``, the
    activation integrating its control (a reference that ramps at the rate in ``ctrl``)."""
    servos = ((SERVO_Q, cfg.servo_stiffness, 1), (SERVO_DQ, cfg.servo_damping, 2))
    for suffix, gains, state in servos:
        for robot in range(NUM_ROBOTS):
            for joint_name, gain in zip(ARM_JOINTS, gains):
                bias = [0.0] * 10
                bias[state] = -gain
                spec.add_actuator(
                    name=f"{robot_prefix(robot)}{joint_name}{suffix}",
                    target=f"{robot_prefix(robot)}{joint_name}",
                    trntype=mujoco.mjtTrn.mjTRN_JOINT,
                    group=SERVO_GROUP,
                    dyntype=mujoco.mjtDyn.mjDYN_INTEGRATOR,
                    gaintype=mujoco.mjtGain.mjGAIN_FIXED,
                    gainprm=[gain] + [0.0] * 9,
                    biastype=mujoco.mjtBias.mjBIAS_AFFINE,
                    biasprm=bias,
                    ctrllimited=mujoco.mjtLimited.mjLIMITED_FALSE,
                    actlimited=mujoco.mjtLimited.mjLIMITED_FALSE,
                )


def build_arena_spec(cfg: ArenaConfig | None = None) -> mujoco.MjSpec:
    """The arena as an MjSpec, every number taken from `cfg` (defaults when ``None``)."""
    cfg = cfg or ArenaConfig()
    spec = mujoco.MjSpec()
    spec.modelname = "spikeball"
    spec.option.timestep = cfg.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.gravity = [0.0, 0.0, -cfg.gravity]
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET
    spec.option.disableactuator = 1 << SERVO_GROUP  # Off until a driver engages the servos.
    spec.compiler.fusestatic = False
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 720
    ground = spec.worldbody.add_geom(
        name=GROUND,
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[8, 8, 0.1],
        solref=list(cfg.ground_solref),
        priority=1,
        friction=cfg.contact_friction,
        rgba=[0.45, 0.6, 0.35, 1],
    )
    _set_bits(ground, _OTHER_BITS)
    spec.worldbody.add_light(
        pos=[0, 0, 4], dir=[0, 0, -1], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    )
    _add_net(spec, cfg)
    for robot in range(NUM_ROBOTS):
        _add_arm(spec, cfg, robot)
    _add_servos(spec, cfg)
    for geom in spec.geoms:
        _set_bits(geom, _OTHER_BITS)
    ball = spec.worldbody.add_body(name=BALL, pos=[0, 0, 1.0])
    ball.add_freejoint(name=BALL)
    ball_geom = ball.add_geom(
        name=BALL,
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=[cfg.ball.radius, 0, 0],
        mass=cfg.ball.mass,
        friction=cfg.contact_friction,
        rgba=[1.0, 0.85, 0.1, 1],
    )
    _set_bits(ball_geom, _BALL_BITS)
    ball_geom.priority = 0
    ready = spec.add_key(name=READY_KEY)
    model = spec.compile()
    qpos = model.qpos0.copy()
    for robot in range(NUM_ROBOTS):
        for joint_name, q in zip(ARM_JOINTS, cfg.ready_q):
            qpos[model.joint(f"{robot_prefix(robot)}{joint_name}").qposadr[0]] = q
    ready.qpos = qpos
    return spec


def build_mj_model(cfg: ArenaConfig | None = None) -> mujoco.MjModel:
    """Compile the arena."""
    return build_arena_spec(cfg).compile()
