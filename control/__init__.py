"""The arms' brains: kinematics, operational-space control, ball prediction, strike planning."""

from control.flight import FlightConfig as FlightConfig
from control.flight import FlightPath as FlightPath
from control.flight import build_flight_config as build_flight_config
from control.flight import compute_flight as compute_flight
from control.impact import ImpactModel as ImpactModel
from control.impact import identify_impact_model as identify_impact_model
from control.intercept import ArmTiming as ArmTiming
from control.intercept import HittingZone as HittingZone
from control.intercept import Intercept as Intercept
from control.intercept import build_hitting_zones as build_hitting_zones
from control.intercept import compute_intercept as compute_intercept
from control.joint_pd import JointPD as JointPD
from control.replay import ContactReplay as ContactReplay
from control.shot import NoStrike as NoStrike
from control.shot import StrikeLimits as StrikeLimits
from control.shot import StrikeState as StrikeState
from control.shot import plan_strike as plan_strike
from control.targets import TargetConfig as TargetConfig
from control.targets import compute_pass_target as compute_pass_target
from control.targets import compute_spike_target as compute_spike_target
