"""State frames: a frozen, array-copied picture of the match at one tick (published and drawn)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from sim.constants import Team
from sim.params import MatchParams
from sim.physics import Physics
from sim.referee_state import RefereeState


def _frozen(array: np.ndarray) -> np.ndarray:
    out = np.array(array, dtype=float)
    out.flags.writeable = False
    return out


@dataclass(frozen=True, kw_only=True)
class StateFrame:
    """Everything a viewer needs at one tick; arrays are read-only copies."""

    tick: int
    """Tick counter."""
    time: float
    """Simulation time [s]."""
    body_names: tuple[str, ...]
    """Names of the drawn bodies (every body but the world), in model order."""
    body_pos: np.ndarray
    """Body frame origins, world frame, shape (n, 3) [m]."""
    body_wxyz: np.ndarray
    """Body orientations as quaternions (w, x, y, z), shape (n, 4)."""
    ball_pos: np.ndarray
    """Ball centre, shape (3,) [m]."""
    ball_vel: np.ndarray
    """Ball velocity, shape (3,) [m/s]."""
    phase: str
    """Referee phase: dead_ball, serve_toss, serve_flight, rally, game_over."""
    game: int
    """Number of the game being played (from 1)."""
    score: tuple[int, int]
    """Points of (red, blue) in this game."""
    games_won: tuple[int, int]
    """Games won by (red, blue)."""
    server: int
    """Robot serving (or about to)."""
    receiver: int
    """Robot receiving the serve."""
    possession: Team
    """Team that must play the ball."""
    touches: int
    """Touches of the team in possession so far."""
    params: MatchParams
    """Live parameters."""
    history_span: tuple[float, float]
    """Earliest and latest sim time that can be sought [s]."""
    finished: bool
    """Every game of the match is played."""

    def to_dict(self) -> dict:
        """JSON-serialisable form (arrays as nested lists)."""
        return {
            "tick": self.tick,
            "time": self.time,
            "bodies": {
                name: {"pos": p.tolist(), "wxyz": q.tolist()}
                for name, p, q in zip(self.body_names, self.body_pos, self.body_wxyz)
            },
            "ball_pos": self.ball_pos.tolist(),
            "ball_vel": self.ball_vel.tolist(),
            "phase": self.phase,
            "game": self.game,
            "score": list(self.score),
            "games_won": list(self.games_won),
            "server": self.server,
            "receiver": self.receiver,
            "possession": self.possession.value,
            "touches": self.touches,
            "params": {k: getattr(self.params, k) for k in self.params.__dataclass_fields__},
            "history_span": list(self.history_span),
            "finished": self.finished,
        }


def compute_body_names(model: mujoco.MjModel) -> tuple[str, ...]:
    """Names of every body but the world, in model order."""
    return tuple(model.body(i).name for i in range(1, model.nbody))


def build_state_frame(
    *,
    tick: int,
    physics: Physics,
    referee: RefereeState,
    game: int,
    scores: Sequence[tuple[int, int]],
    params: MatchParams,
    history_start: float,
    finished: bool,
    body_names: tuple[str, ...],
) -> StateFrame:
    """The frame of a match now (copies ~2 kB of arrays); `scores` are the finished games'."""
    pos, wxyz = physics.body_poses()
    red = sum(1 for s in scores if s[0] > s[1])
    return StateFrame(
        tick=tick,
        time=physics.time,
        body_names=body_names,
        body_pos=_frozen(pos[1:]),
        body_wxyz=_frozen(wxyz[1:]),
        ball_pos=_frozen(physics.ball_pos()),
        ball_vel=_frozen(physics.ball_vel()),
        phase=referee.phase.value,
        game=game,
        score=referee.score,
        games_won=(red, len(scores) - red),
        server=referee.server,
        receiver=referee.receiver,
        possession=referee.possession,
        touches=referee.touches,
        params=params,
        history_span=(min(history_start, physics.time), physics.time),
        finished=finished,
    )
