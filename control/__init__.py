"""The arms' brains: kinematics, the ball side (`control.ball`), the arm side (`control.arm`),
the arm driver and the strategy."""

from control.kinematics import ArenaKinematics as ArenaKinematics
