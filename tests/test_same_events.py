"""The match plays the same game as recorded: the first 10 s of four seeded games, event by event.

The files in ``tests/data`` are the event logs of ``spikeball run --seed S --points-to-win 7``
(``--no-gravity`` for seed 4) cut at 10 s of sim time. A change that alters what the match does
fails here; a change meant to alter it re-records them (and says why in its commit).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from server.match import Match, MatchConfig
from sim.params import MatchParams

DATA = Path(__file__).parent / "data"
SECONDS = 10.0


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
        assert a == b, f"event {k} differs"
    assert len(got) == len(expected)
