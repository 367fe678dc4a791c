"""The arm side: IK, joint trajectories, the arm planner, paddle targets, tracking, OSC, joint PD."""

from control.arm.joint_pd import JointPD as JointPD
from control.arm.joint_plan import JointPlan as JointPlan
from control.arm.osc import NonFiniteControl as NonFiniteControl
from control.arm.osc import OperationalSpaceController as OperationalSpaceController
from control.arm.osc_config import OscConfig as OscConfig
from control.arm.paddle_targets import PaddleTargets as PaddleTargets
from control.arm.plan_config import ArmPlanConfig as ArmPlanConfig
from control.arm.planner import ArmPlanner as ArmPlanner
from control.arm.planner import PlanFailure as PlanFailure
from control.arm.tracker import PaddleTracker as PaddleTracker
