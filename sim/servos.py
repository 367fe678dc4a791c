"""The arms' joint servos: joint feedback at every physics step, inside MuJoCo.

Each arm joint has, besides its torque motor, two actuators of group `sim.arena.SERVO_GROUP`::

    position servo   kp (a_q  - q)      a_q  ramps:  d a_q  / dt = ctrl_q
    velocity servo   kv (a_dq - dq)     a_dq ramps:  d a_dq / dt = ctrl_dq

(gains `ArenaConfig.servo_stiffness` and `servo_damping`). Their references ``a_q``, ``a_dq`` are
MuJoCo activations, part of the integration state like the controls, so a snapshot and a replay
carry them. A controller slower than the physics sets the references and their rates when it
runs, and the servos hold the joints to them in between. The joint's total actuator torque
(motor and servos) is clamped to its limit (`sim.panda`). The servos are disabled in the model
until `JointServos.engage` turns them on.
"""

from __future__ import annotations

import mujoco
import numpy as np

from sim.arena import SERVO_DQ, SERVO_GROUP, SERVO_Q
from sim.config import ArenaConfig
from sim.constants import ARM_JOINTS, NUM_ROBOTS, robot_prefix


def block_view(array: np.ndarray, idx: np.ndarray) -> np.ndarray | None:
    """``array[idx]`` as a view when the indices `idx` (any shape) are one contiguous run."""
    start = int(idx.flat[0])
    if not np.array_equal(idx.reshape(-1), np.arange(start, start + idx.size)):
        return None
    return array[start : start + idx.size].reshape(idx.shape)


class JointServos:
    """The position and velocity servos of every arm joint, (2, 4, 7) of each."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, cfg: ArenaConfig) -> None:
        self._model, self._data = model, data
        self.idx = np.array(
            [
                [
                    [model.actuator(f"{robot_prefix(r)}{j}{suffix}").id for j in ARM_JOINTS]
                    for r in range(NUM_ROBOTS)
                ]
                for suffix in (SERVO_Q, SERVO_DQ)
            ]
        )
        """Actuator ids, (2, 4, 7): the position servos, then the velocity servos."""
        self._act = model.actuator_actadr[self.idx]
        gains = np.array([cfg.servo_stiffness, cfg.servo_damping], dtype=float)
        self._gains = np.repeat(gains[:, None], NUM_ROBOTS, axis=1)
        self._act_view = block_view(data.act, self._act)
        self._ctrl_view = block_view(data.ctrl, self.idx)

    @property
    def engaged(self) -> bool:
        """Whether the servos act."""
        return not self._model.opt.disableactuator & (1 << SERVO_GROUP)

    def engage(self, on: bool) -> None:
        """Turn the servos on or off (a model option: not part of a snapshot)."""
        bit = 1 << SERVO_GROUP
        opt = self._model.opt
        opt.disableactuator = (opt.disableactuator & ~bit) | (0 if on else bit)

    def set_references(self, refs: np.ndarray) -> None:
        """The references from now on, (4, 4, 7): every arm joint's position [rad], speed [rad/s],
        position rate [rad/s] and speed rate [rad/s^2] (each reference ramps at its rate)."""
        if self._act_view is None or self._ctrl_view is None:
            self._data.act[self._act] = refs[:2]
            self._data.ctrl[self.idx] = refs[2:]
        else:
            self._act_view[...] = refs[:2]
            self._ctrl_view[...] = refs[2:]

    def compute_torques(self, refs: np.ndarray, state: np.ndarray) -> np.ndarray:
        """The servos' joint torques (4, 7) [N m] for references `refs` (as in `set_references`)
        at the arms' joint positions [rad] and speeds [rad/s] `state`, (2, 4, 7)."""
        gap = np.subtract(refs[:2], state)
        gap *= self._gains
        return np.add(gap[0], gap[1], out=gap[0])
