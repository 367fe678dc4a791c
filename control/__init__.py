"""The arms' brains: kinematics, operational-space control, ball prediction, strike planning."""

from control.joint_pd import JointPD as JointPD
