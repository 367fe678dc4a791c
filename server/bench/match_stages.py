"""Per-stage wall time of a match's ticks, by wrapping its parts (nothing in the match changes).

`timed_stages(match, timer)` replaces the parts of one `Match` by timed wrappers for the duration
of a ``with`` block and puts the originals back after it; a match outside the block is untouched,
so timing costs nothing when it is off. Each wrapper calls through and returns what the original
returns, so the match plays exactly as it would.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import ModuleType
from typing import Any

import server.match as match_module
from server.match import Match

STAGES = (
    "physics",
    "contacts",
    "referee",
    "strategy",
    "arm_control",
    "history",
    "publishing",
    "other",
)
"""The stages, in tick order; ``other`` is the tick's own glue (commands, toss, bookkeeping)."""

# (stage, object path from the match, attribute): the parts of a tick and the stage each counts in.
_PARTS = (
    ("other", "", "advance"),
    ("other", "", "tick"),
    ("physics", "physics", "step"),
    ("contacts", "physics._tracker", "update"),
    ("arm_control", "driver", "compute_torques"),
    ("arm_control", "driver", "update_plans"),
    ("referee", "attempts", "update"),
    ("referee", "attempts", "update_started"),
    ("referee", "attempts", "update_rally_over"),
    ("strategy", "", "_decide"),
    ("strategy", "physics", "observe"),
    ("strategy", "strategy", "end_rally"),
    ("strategy", "strategy", "compute_toss"),
    ("history", "", "snapshot"),
    ("history", "history", "update"),
)
# The rules are module functions that `server.match` imported by name.
_REFEREE_FUNCTIONS = ("update_referee", "begin_serve", "void_rally", "build_referee")


class StageTimer:
    """Exclusive wall time per stage: time in a nested stage counts for the inner one only."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = dict.fromkeys(STAGES, 0.0)
        """Wall time per stage so far [s]."""
        self._stack: list[str] = []
        self._mark = 0.0

    def wrap(self, stage: str, fn: Callable[..., Any]) -> Callable[..., Any]:
        """`fn`, its calls timed as `stage`."""
        seconds, stack, clock = self.seconds, self._stack, time.perf_counter

        def timed(*args: Any, **kwargs: Any) -> Any:
            now = clock()
            if stack:
                seconds[stack[-1]] += now - self._mark
            stack.append(stage)
            self._mark = now
            try:
                return fn(*args, **kwargs)
            finally:
                now = clock()
                seconds[stack.pop()] += now - self._mark
                self._mark = now

        return timed


def _resolve(match: Match, path: str) -> Any:
    obj: Any = match
    for name in filter(None, path.split(".")):
        obj = getattr(obj, name)
    return obj


@contextmanager
def timed_stages(match: Match, timer: StageTimer) -> Iterator[None]:
    """Within the block, `match`'s parts report their wall time to `timer`."""
    undo: list[tuple[Any, str, Any]] = []

    def patch(obj: Any, name: str, stage: str) -> None:
        original = getattr(obj, name, None)
        if original is None:
            return  # A part this version of the match does not have.
        own = isinstance(obj, ModuleType) or name in vars(obj)
        setattr(obj, name, timer.wrap(stage, original))
        undo.append((obj, name, original if own else None))

    try:
        for stage, path, name in _PARTS:
            patch(_resolve(match, path), name, stage)
        for name in _REFEREE_FUNCTIONS:
            patch(match_module, name, "referee")
        yield
    finally:
        for obj, name, original in reversed(undo):
            if original is None:
                delattr(obj, name)  # The class's own method shows through again.
            else:
                setattr(obj, name, original)
