"""The Spikeball world: arena building, physics ownership, contact events (no I/O)."""

from sim.arena import build_arena_spec as build_arena_spec
from sim.arena import build_mj_model as build_mj_model
from sim.arena import paddle_site_name as paddle_site_name
from sim.config import ArenaConfig as ArenaConfig
from sim.config import BallConfig as BallConfig
from sim.config import NetConfig as NetConfig
from sim.config import PaddleConfig as PaddleConfig
from sim.constants import NUM_ROBOTS as NUM_ROBOTS
from sim.constants import ROBOT_TEAM as ROBOT_TEAM
from sim.constants import Team as Team
from sim.contacts import ContactEvent as ContactEvent
from sim.contacts import ContactKind as ContactKind
from sim.physics import Physics as Physics
from sim.physics_records import PhysicsSnapshot as PhysicsSnapshot
from sim.physics_records import StepResult as StepResult
