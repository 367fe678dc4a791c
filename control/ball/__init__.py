"""The ball side: flight prediction, net replay, impact models, intercepts, strike solutions, aim."""

from control.ball.aim import TargetConfig as TargetConfig
from control.ball.aim import compute_best_feed_target as compute_best_feed_target
from control.ball.aim import compute_pass_target as compute_pass_target
from control.ball.aim import compute_spike_target as compute_spike_target
from control.ball.flight import FlightConfig as FlightConfig
from control.ball.flight import build_flight_config as build_flight_config
from control.ball.flight import compute_flight as compute_flight
from control.ball.impact import ImpactModel as ImpactModel
from control.ball.impact import identify_impact_model as identify_impact_model
from control.ball.intercept import ArmTiming as ArmTiming
from control.ball.intercept import HittingZone as HittingZone
from control.ball.intercept import Intercept as Intercept
from control.ball.intercept import build_hitting_zones as build_hitting_zones
from control.ball.intercept import compute_intercept as compute_intercept
from control.ball.net_replay import ContactReplay as ContactReplay
from control.ball.path import FlightPath as FlightPath
from control.ball.strike import NoStrike as NoStrike
from control.ball.strike import StrikeLimits as StrikeLimits
from control.ball.strike import StrikeState as StrikeState
from control.ball.strike import compute_strike as compute_strike
