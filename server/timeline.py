"""The commands of a match's timeline: submitted, applied at a tick, and replayed after a seek.

A seek restores the keyframe before the target and re-simulates to it; the commands applied in
that stretch are part of the timeline and are applied again at the same ticks, so the match is
exactly as it was then. Commands submitted but not applied yet wait through a seek and are applied
at the first tick after it. The commands of the tick that starts at the seek target are applied
again when that tick runs (a seek to the very moment of a change keeps it, as a fresh run from
there would have it); those of later ticks belong to the future that the seek discards.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True, kw_only=True)
class Command:
    """A parameter change applied at the start of a tick."""

    tick: int
    """Tick at whose start it was applied."""
    name: str
    """Parameter name."""
    value: Any
    """New value (validated)."""


_NEVER = 2**62  # More ticks than any match plays.


class Timeline:
    """Pending and applied commands; `take` yields what a tick applies."""

    def __init__(self) -> None:
        self.pending: list[tuple[str, Any]] = []
        """Submitted, not applied yet (applied at the next tick that is not a replay)."""
        self.applied: list[Command] = []
        """Every command applied, in order."""
        self._replay: deque[Command] = deque()
        self._in_replay = False

    @property
    def replaying(self) -> bool:
        """A seek is re-simulating toward its target."""
        return self._in_replay

    def submit(self, name: str, value: Any) -> None:
        """Queue a (validated) change for the next tick."""
        self.pending.append((name, value))

    def quiet_ticks(self, tick: int) -> int:
        """How many ticks from `tick` on apply no command (0: `tick` applies one)."""
        if self._in_replay:
            return self._replay[0].tick - tick if self._replay else _NEVER
        return 0 if self.pending else _NEVER

    def take(self, tick: int) -> list[tuple[str, Any]]:
        """The changes to apply at the start of `tick`; they are recorded as applied there.

        During a replay, the recorded commands of `tick`; otherwise every pending one.
        """
        if self._in_replay:
            out = []
            while self._replay and self._replay[0].tick == tick:
                out.append(self._replay.popleft())
            self.applied.extend(out)
            return [(c.name, c.value) for c in out]
        taken = self.pending
        if not taken:
            return taken  # Nothing submitted (most ticks): the empty list itself.
        self.pending = []
        self.applied.extend(Command(tick=tick, name=n, value=v) for n, v in taken)
        return taken

    def begin_replay(self, from_tick: int) -> None:
        """Re-simulation restarts at `from_tick`: its commands from then on will be applied again."""
        keep = [c for c in self.applied if c.tick < from_tick]
        self._replay = deque(c for c in self.applied if c.tick >= from_tick)
        self.applied = keep
        self._in_replay = True

    def end_replay(self, next_tick: int) -> None:
        """The seek reached its target, the start of `next_tick`: the commands recorded for that
        tick are applied there again (before any pending one), as the first time; later ones are
        the discarded future."""
        due = [(c.name, c.value) for c in self._replay if c.tick == next_tick]
        self.pending = due + self.pending
        self._replay.clear()
        self._in_replay = False
