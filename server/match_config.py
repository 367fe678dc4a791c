"""What a match is made of (`MatchConfig`) and what one of its keyframes holds (`MatchSnapshot`)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from control.strategy_config import StrategyConfig
from server.attempts import OpenAttempt
from sim import ArenaConfig
from sim.config import check_count
from sim.params import MatchParams
from sim.physics_records import PhysicsSnapshot
from sim.referee_state import RefereeConfig, RefereeState


@dataclass(frozen=True, kw_only=True)
class MatchConfig:
    """A match: arena, rules, initial parameters, seed, history."""

    seed: int = 0
    """Seed of the match's one random generator."""
    games: int = 1
    """Games to play."""
    params: MatchParams = field(default_factory=MatchParams)
    """Initial live parameters."""
    arena: ArenaConfig = field(default_factory=ArenaConfig)
    """The world."""
    referee: RefereeConfig = field(default_factory=RefereeConfig)
    """Rules (its `points_to_win` is overridden by `params.points_to_win`)."""
    strategy: StrategyConfig = field(default_factory=StrategyConfig)
    """Play settings."""
    substeps: int = 1
    """Physics substeps per tick (control period = substeps x timestep)."""
    serve_pause: float = 0.5
    """Dead-ball time between a point (or a service fault) and the next toss [s]."""
    keyframe_interval: float = 0.1
    """Sim time between history keyframes [s]."""
    history_horizon: float = 900.0
    """Sim time of history kept for seeking [s]."""

    def __post_init__(self) -> None:
        if (
            isinstance(self.games, bool)
            or not isinstance(self.games, int)
            or not 1 <= self.games <= 10_000
        ):
            raise ValueError(f"`games` must be an integer in [1, 10000], got {self.games!r}")
        if not 0 <= self.seed < 2**63:
            raise ValueError(f"`seed` must be in [0, 2^63), got {self.seed}")
        check_count("substeps", self.substeps, 1, 10)


@dataclass(frozen=True, kw_only=True)
class MatchSnapshot:
    """The whole match at one tick (what a history keyframe holds)."""

    tick: int
    physics: PhysicsSnapshot
    referee: RefereeState
    strategy: Any
    rng: Mapping[str, Any]
    params: MatchParams
    game: int
    scores: tuple
    next_serve: float
    serve_state: PhysicsSnapshot | None
    attempts: tuple[OpenAttempt, ...]
    n_events: int

    @property
    def nbytes(self) -> int:
        """Memory this snapshot adds [bytes]: the physics state plus its small Python objects.

        Joint plans and the serve state are immutable and shared with neighbouring snapshots,
        so they are not counted per snapshot (`spikeball bench history` measures the process).
        """
        return self.physics.nbytes + 1024
