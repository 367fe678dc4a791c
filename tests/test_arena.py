"""The arena's geometry, teams, actuators and collision filter."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from sim import NUM_ROBOTS, ROBOT_TEAM, ArenaConfig, Team, paddle_site_name
from sim.arena import BALL, NET_SURFACE, SERVO_DQ, SERVO_GROUP, SERVO_Q, rim_geom_name
from sim.constants import ARM_JOINTS, robot_prefix, team_robots

EXPECTED_BASES = [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)]


def _data(mj_model: mujoco.MjModel) -> mujoco.MjData:
    data = mujoco.MjData(mj_model)
    mujoco.mj_resetDataKeyframe(mj_model, data, 0)
    mujoco.mj_forward(mj_model, data)
    return data


@pytest.mark.parametrize("robot", range(NUM_ROBOTS))
def test_arena_places_each_base_at_its_corner_facing_the_net(mj_model, robot):
    data = _data(mj_model)
    base = data.body(f"{robot_prefix(robot)}panda_link0")
    np.testing.assert_allclose(base.xpos, [*EXPECTED_BASES[robot], 0.0], atol=1e-9)
    x_axis = base.xmat.reshape(3, 3)[:, 0]
    to_net = -base.xpos / np.linalg.norm(base.xpos)
    np.testing.assert_allclose(x_axis, to_net, atol=1e-9)


def test_arena_numbers_robots_counter_clockwise_from_plus_plus(mj_model):
    data = _data(mj_model)
    angles = [
        math.atan2(*data.body(f"{robot_prefix(r)}panda_link0").xpos[1::-1]) % (2 * math.pi)
        for r in range(NUM_ROBOTS)
    ]
    assert angles == sorted(angles)
    assert angles[0] == pytest.approx(math.pi / 4)


def test_teams_put_partners_side_by_side_and_opponents_across():
    assert team_robots(Team.RED) == (0, 3)
    assert team_robots(Team.BLUE) == (1, 2)
    for robot in range(NUM_ROBOTS):
        across = (robot + 2) % NUM_ROBOTS
        assert ROBOT_TEAM[across] is not ROBOT_TEAM[robot]


def test_net_surface_is_official_size_and_height(mj_model):
    data = _data(mj_model)
    cfg = ArenaConfig()
    surface = mj_model.geom(NET_SURFACE)
    top = data.geom(NET_SURFACE).xpos[2] + surface.size[1]
    assert top == pytest.approx(0.203, abs=1e-9)
    # The rim capsules' centre line is the set's 0.914 m diameter.
    for k in range(cfg.net.rim_segments):
        centre = data.geom(rim_geom_name(k)).xpos
        assert math.hypot(centre[0], centre[1]) == pytest.approx(
            0.457 * math.cos(math.pi / cfg.net.rim_segments), abs=1e-6
        )
        assert centre[2] == pytest.approx(0.203, abs=1e-9)
    assert surface.size[0] + cfg.net.rim_radius == pytest.approx(0.457)


def test_ball_is_official_size_and_free(mj_model):
    ball = mj_model.geom(BALL)
    assert ball.size[0] == pytest.approx(0.0485)
    assert 2 * math.pi * ball.size[0] == pytest.approx(12 * 0.0254, rel=0.01)
    assert mj_model.joint(BALL).type[0] == mujoco.mjtJoint.mjJNT_FREE
    assert mj_model.body(BALL).mass[0] == pytest.approx(ArenaConfig().ball.mass)


def test_each_arm_joint_has_a_motor_and_two_servos_whose_sum_is_clamped_to_panda_limits(mj_model):
    limits = [87, 87, 87, 87, 12, 12, 12]
    for robot in range(NUM_ROBOTS):
        for joint, limit in zip(ARM_JOINTS, limits):
            name = f"{robot_prefix(robot)}{joint}"
            for suffix in ("", SERVO_Q, SERVO_DQ):
                act = mj_model.actuator(name + suffix)
                assert mj_model.joint(act.trnid[0]).name == name
            joint_id = mj_model.joint(name).id
            np.testing.assert_allclose(mj_model.jnt_actfrcrange[joint_id], [-limit, limit])
            assert mj_model.jnt_actfrclimited[joint_id]
            assert mj_model.actuator(name + SERVO_Q).group == SERVO_GROUP
    assert mj_model.nu == 28 * 3
    assert mj_model.opt.disableactuator == 1 << SERVO_GROUP  # The servos are off by default.


def test_paddle_normal_points_at_the_net_in_the_ready_pose(mj_model):
    data = _data(mj_model)
    for robot in range(NUM_ROBOTS):
        site = data.site(paddle_site_name(robot))
        normal = site.xmat.reshape(3, 3)[:, 2]
        to_net = -site.xpos[:2] / np.linalg.norm(site.xpos[:2])
        assert np.dot(normal[:2], to_net) / np.linalg.norm(normal[:2]) > 0.99
        assert 0.3 < site.xpos[2] < 0.9


def test_arms_never_collide_with_themselves_or_each_other(mj_model):
    """Random joint vectors (links overlapping freely) produce no contacts without the ball."""
    data = mujoco.MjData(mj_model)
    rng = np.random.default_rng(0)
    low, high = [], []
    for robot in range(NUM_ROBOTS):
        for joint in ARM_JOINTS:
            low.append(mj_model.joint(f"{robot_prefix(robot)}{joint}").range[0])
            high.append(mj_model.joint(f"{robot_prefix(robot)}{joint}").range[1])
    adrs = [
        mj_model.joint(f"{robot_prefix(r)}{j}").qposadr[0]
        for r in range(NUM_ROBOTS)
        for j in ARM_JOINTS
    ]
    ball = mj_model.joint(BALL).qposadr[0]
    for _ in range(200):
        data.qpos[adrs] = rng.uniform(low, high)
        data.qpos[ball : ball + 3] = (0.0, 5.0, 3.0)
        mujoco.mj_forward(mj_model, data)
        assert data.ncon == 0


def test_ready_pose_starts_without_contacts(mj_model):
    data = _data(mj_model)
    assert data.ncon == 0


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("ball.radius", -0.01),
        ("net.restitution", 1.2),
        ("paddle.restitution", -0.1),
        ("net.radius", 0.0),
        ("timestep", 0.01),
    ],
)
def test_config_rejects_out_of_range_value_naming_the_field(field, value):
    from sim import BallConfig, NetConfig, PaddleConfig

    group, _, name = field.rpartition(".")
    with pytest.raises(ValueError, match=rf"`{field}`"):
        if group == "ball":
            BallConfig(**{name: value})
        elif group == "net":
            NetConfig(**{name: value})
        elif group == "paddle":
            PaddleConfig(**{name: value})
        else:
            ArenaConfig(**{name: value})


@pytest.mark.parametrize("robot", [-1, 4, 1.5, "2", True])
def test_robot_index_outside_0_to_3_is_rejected(robot):
    with pytest.raises(ValueError, match="0-3"):
        robot_prefix(robot)


@pytest.mark.parametrize(
    ("gains", "message"),
    [
        ({"servo_stiffness": (700.0,) * 6}, "`servo_stiffness` must have 7 values"),
        ({"servo_damping": (5.0,) * 6 + (-1.0,)}, r"`servo_damping\[6\]`"),
        ({"servo_stiffness": (float("nan"),) * 7}, r"`servo_stiffness\[0\]`"),
    ],
)
def test_servo_gains_must_be_seven_finite_non_negative_values(gains, message):
    with pytest.raises(ValueError, match=message):
        ArenaConfig(**gains)
