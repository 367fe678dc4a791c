"""Desired paddle states of the four arms: the input of the operational-space controller.

`PaddleTargets` holds one row per arm in preallocated arrays the controller reads every step.
`PaddleTargets.set` checks its input (finite numbers, a known robot) and clamps positions to the
arm's workspace, flagging the arm in `clamped`; writers that have already checked their values
(trajectory playback) may assign the rows directly.
"""

from __future__ import annotations

import numpy as np

from control.rotations import compute_quat_to_mat
from sim import NUM_ROBOTS
from sim.config import check_vector
from sim.constants import check_robot


class PaddleTargets:
    """Desired pose, velocity and acceleration of each paddle face, plus a joint posture.

    Attributes:
        pos: Face centre, world frame, shape (4, 3) [m].
        rot: Face orientation (columns: the face's axes in the world), shape (4, 3, 3).
        vel: Linear; angular velocity, world axes, shape (4, 6) [m/s, rad/s].
        acc: Linear; angular acceleration, world axes, shape (4, 6) [m/s^2, rad/s^2].
        posture: Null-space joint posture, shape (4, 7) [rad].
        clamped: Whether the last `set` of each arm moved the position into the workspace.
        shoulders: Centre of each arm's workspace sphere (joint 2 axis), shape (4, 3) [m].
        reach: Radius of the workspace sphere of the paddle centre [m].
        min_height: Lowest allowed paddle centre [m].
    """

    def __init__(self, *, shoulders: np.ndarray, reach: float, min_height: float = 0.05) -> None:
        n = NUM_ROBOTS
        self.pose_rows = np.zeros((n, 3, 7))
        """``[R | p | -I]`` per arm, shape (4, 3, 7): the controller's pose error is one product."""
        self.pose_rows[:, :, 4:] = -np.eye(3)
        self.pos = self.pose_rows[:, :, 3]
        self.rot = self.pose_rows[:, :, :3]
        self.rot[:] = np.eye(3)
        self.vel = np.zeros((n, 6))
        self.acc = np.zeros((n, 6))
        self.posture = np.zeros((n, 7))
        self.clamped = np.zeros(n, dtype=bool)
        self.shoulders = np.array(shoulders, dtype=float).reshape(n, 3)
        self.reach = float(reach)
        self.min_height = float(min_height)

    def compute_clamped(self, robot: int, pos) -> tuple[np.ndarray, bool]:
        """`pos` [m] moved to the nearest point of `robot`'s workspace, and whether it moved."""
        check_robot(robot)
        p = check_vector("pos", pos, 3).copy()
        moved = False
        offset = p - self.shoulders[robot]
        dist = float(np.linalg.norm(offset))
        if dist > self.reach:
            p = self.shoulders[robot] + offset * (self.reach / dist)
            moved = True
        if p[2] < self.min_height:
            p[2] = self.min_height
            moved = True
        return p, moved

    def set(
        self,
        robot: int,
        *,
        pos,
        wxyz=None,
        rot=None,
        vel=(0.0, 0.0, 0.0),
        angvel=(0.0, 0.0, 0.0),
        acc=(0.0, 0.0, 0.0),
        angacc=(0.0, 0.0, 0.0),
    ) -> bool:
        """Set `robot`'s target; returns ``True`` when the position had to be clamped.

        Args:
            robot: Robot index 0-3.
            pos: Face centre [m].
            wxyz: Face orientation as a unit quaternion (w, x, y, z); or give `rot`.
            rot: Face orientation as a rotation matrix (3, 3).
            vel, angvel: Desired linear [m/s] and angular [rad/s] velocity.
            acc, angacc: Feed-forward linear [m/s^2] and angular [rad/s^2] acceleration.

        Raises:
            ValueError: unknown robot, a non-finite value, a wrong shape, or no orientation;
                nothing is changed then.
        """
        check_robot(robot)
        if (wxyz is None) == (rot is None):
            raise ValueError("give exactly one of `wxyz` and `rot`")
        if rot is None:
            quat = check_vector("wxyz", wxyz, 4)
            if not 0.5 < np.linalg.norm(quat) < 2.0:
                raise ValueError(f"`wxyz` must be a unit quaternion, got {quat}")
            r = compute_quat_to_mat(quat)
        else:
            r = np.asarray(rot, dtype=float)
            if r.shape != (3, 3) or not np.isfinite(r).all():
                raise ValueError(f"`rot` must be a finite (3, 3) matrix, got {r!r}")
            if np.abs(r.T @ r - np.eye(3)).max() > 1e-6:
                raise ValueError("`rot` must be a rotation matrix")
        v = np.concatenate([check_vector("vel", vel, 3), check_vector("angvel", angvel, 3)])
        a = np.concatenate([check_vector("acc", acc, 3), check_vector("angacc", angacc, 3)])
        p, moved = self.compute_clamped(robot, pos)
        if moved:  # A clamped target is held still: its velocity would drive further out.
            v[:] = 0.0
            a[:] = 0.0
        self.pos[robot], self.rot[robot], self.vel[robot], self.acc[robot] = p, r, v, a
        self.clamped[robot] = moved
        return moved

    def set_posture(self, robot: int, q) -> None:
        """Set `robot`'s null-space joint posture `q` (7,) [rad]."""
        check_robot(robot)
        self.posture[robot] = check_vector("q", q, 7)
