"""The planner's exact memo and its step-by-step computations."""

from __future__ import annotations

import numpy as np

from control.arm.memo import MEMO_SIZE, Memo, compute_memo_key, run_to_end


def test_memo_answers_the_same_inputs_from_memory_and_different_ones_anew():
    memo, calls = Memo(), []

    def square(x):
        calls.append(x)
        return x @ x

    a = np.array([1.0, 2.0])
    assert memo.get(compute_memo_key(a, 1), square, a) == 5.0
    assert memo.get(compute_memo_key(a.copy(), 1), square, a) == 5.0  # Same values: remembered.
    b = np.array([1.0, 2.0 + 1e-15])
    memo.get(compute_memo_key(b, 1), square, b)  # Any difference in the bits: computed anew.
    memo.get(compute_memo_key(a, 2), square, a)
    assert len(calls) == 3 and memo.hits == 1


def test_memo_keeps_only_the_latest_results():
    memo, calls = Memo(), []
    for k in range(MEMO_SIZE + 1):
        memo.get((k,), calls.append, k)
    memo.get((MEMO_SIZE,), calls.append, MEMO_SIZE)  # The latest: still held.
    memo.get((0,), calls.append, 0)  # The oldest: dropped, so computed again.
    assert calls == [*range(MEMO_SIZE + 1), 0]
    memo.clear()
    memo.get((MEMO_SIZE,), calls.append, MEMO_SIZE)
    assert calls[-1] == MEMO_SIZE and memo.hits == 1


def test_run_to_end_returns_what_the_steps_return():
    def steps():
        for _ in range(3):
            yield None
        return "done"

    assert run_to_end(steps()) == "done"
