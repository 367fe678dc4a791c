"""Exact memos and step-by-step computations of the arm planner.

A strike's tries often ask the same question again (the same contact from the same arm state):
`Memo` answers it with the result computed before, bit for bit, keyed by the exact inputs
(`compute_memo_key`). Planning runs a few milliseconds at a time as generators that yield
``None`` between their parts; `run_to_end` runs one to its return value.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Generator
from typing import TypeVar

import numpy as np

T = TypeVar("T")

MEMO_SIZE = 32
"""Results a memo keeps, keyed by their exact inputs (the latest ones)."""


def compute_memo_key(*parts) -> tuple:
    """A memo key of `parts`: arrays by their bytes (their values exactly), the rest as they are."""
    return tuple(p.tobytes() if isinstance(p, np.ndarray) else p for p in parts)


class Memo:
    """The latest `MEMO_SIZE` results of a pure computation, by the exact inputs' key."""

    def __init__(self) -> None:
        self._results: OrderedDict[tuple, object] = OrderedDict()
        self.hits = 0
        """Answers given from the memo."""

    def get(self, key: tuple, compute: Callable[..., T], *args) -> T:
        """The result for `key`: ``compute(*args)`` when it is not held."""
        results = self._results
        if key in results:
            results.move_to_end(key)
            self.hits += 1
            return results[key]  # type: ignore[return-value]
        value = results[key] = compute(*args)
        if len(results) > MEMO_SIZE:
            results.popitem(last=False)
        return value

    def clear(self) -> None:
        """Hold nothing."""
        self._results.clear()


def run_to_end(steps: Generator[None, None, T]) -> T:
    """Run a step-by-step computation (a generator that yields ``None``) to its return value."""
    while True:
        try:
            next(steps)
        except StopIteration as stop:
            return stop.value
