"""The match plays the same game as recorded: the first 10 s of four seeded games, event by event.

The files in ``tests/data`` are the event logs of ``spikeball run --seed S --points-to-win 7``
(``--no-gravity`` for seed 4) cut at 10 s of sim time. A change that alters what the match does
fails here; a change meant to alter it re-records them (and says why in its commit).

Every event, its type, its fields and every non-float value must match; floats must agree to
`FLOAT_TOLERANCE`. On one machine the games are bit for bit the same (test_match.py checks that
in one process), but CPUs with other vector units round the last bits of MuJoCo's and numpy's
math differently: measured on two kinds of machine, the first 10 s of these games differ by at
most 4e-10 (a position in metres, an intercept, a time in seconds), and no event, type, actor or
count differs; the smallest change of play seen (the control change of one commit) moved a net
contact by 6e-6 m by 10 s.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from server.match import Match, MatchConfig
from sim.params import MatchParams

DATA = Path(__file__).parent / "data"
SECONDS = 10.0
FLOAT_TOLERANCE = 1e-7


def _assert_same(got, expected, where: str) -> None:
    """Same structure and values, floats to within `FLOAT_TOLERANCE` (absolute)."""
    if isinstance(expected, float) or isinstance(got, float):
        assert isinstance(got, (int, float)) and isinstance(expected, (int, float)), where
        assert abs(got - expected) <= FLOAT_TOLERANCE, f"{where}: {got!r} != {expected!r}"
    elif isinstance(expected, dict):
        assert isinstance(got, dict) and got.keys() == expected.keys(), where
        for key in expected:
            _assert_same(got[key], expected[key], f"{where}.{key}")
    elif isinstance(expected, list):
        assert isinstance(got, list) and len(got) == len(expected), where
        for k, (a, b) in enumerate(zip(got, expected)):
            _assert_same(a, b, f"{where}[{k}]")
    else:
        assert got == expected, f"{where}: {got!r} != {expected!r}"


@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "seed", "gravity"),
    [("seed1", 1, True), ("seed2", 2, True), ("seed3", 3, True), ("seed4_no_gravity", 4, False)],
)
def test_seeded_game_gives_the_recorded_events(name, seed, gravity):
    expected = [
        json.loads(line) for line in (DATA / f"events_{name}.jsonl").read_text().splitlines()
    ]
    match = Match(MatchConfig(seed=seed, params=MatchParams(points_to_win=7, gravity=gravity)))
    events: list[dict] = []
    while match.time < SECONDS:
        events.extend(match.tick())
    got = [json.loads(json.dumps(e.to_dict())) for e in events if e.time <= SECONDS]
    for k, (a, b) in enumerate(zip(got, expected)):
        _assert_same(a, b, f"event {k} ({b['type']})")
    assert len(got) == len(expected)
