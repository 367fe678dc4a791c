"""``spikeball bench match``: timing the stages leaves the match as it is; the bench's JSON line."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

import server.match as match_module
from server.bench.match_stages import STAGES, StageTimer, timed_stages
from server.match import Match, MatchConfig


def _play(match: Match, ticks: int) -> list[dict]:
    return [e.to_dict() for _ in range(ticks) for e in match.tick()]


def _advance(match: Match, ticks: int) -> list[dict]:
    return [e.to_dict() for e in match.advance(ticks)]


def test_timed_stages_leave_the_events_unchanged_and_put_every_part_back():
    plain, timed, timer = Match(MatchConfig(seed=1)), Match(MatchConfig(seed=1)), StageTimer()
    referee = match_module.update_referee
    events = []
    for k in range(6):  # Timed and plain chunks in turn, tick by tick and advanced.
        if k % 2:
            with timed_stages(timed, timer):
                events += _play(timed, 250) if k % 4 == 1 else _advance(timed, 250)
        else:
            events += _play(timed, 250)
    assert events == _play(plain, 1500) and events
    assert not {"tick", "advance"} & set(vars(timed)) and "step" not in vars(timed.physics)
    assert match_module.update_referee is referee
    assert set(timer.seconds) == set(STAGES)
    assert all(timer.seconds[s] > 0 for s in ("physics", "arm_control", "strategy", "other"))


def test_bench_match_ends_with_one_json_line_with_floor_ratio_stages_and_ticks():
    out = subprocess.run(
        [sys.executable, "-m", "server", "bench", "match", "--seconds", "1"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert "warning" not in out.stdout  # Each chunk played the same all three ways.
    summary = json.loads(out.stdout.strip().splitlines()[-1])
    assert summary["bench"] == "match" and summary["realtime_factor"] > 0
    ratio = summary["realtime_factor"] / summary["bare_realtime_factor"]
    assert summary["ratio_to_bare"] == pytest.approx(ratio, rel=0.01)
    tick_ratio = summary["tick_realtime_factor"] / summary["bare_realtime_factor"]
    assert summary["tick_ratio_to_bare"] == pytest.approx(tick_ratio, rel=0.01)
    assert set(summary["us_per_sim_ms"]) == {*STAGES, "total"}
    assert 0 < summary["tick_ms_median"] <= summary["tick_ms_p999"] <= summary["tick_ms_max"]
    assert summary["peak_rss_mb"] > 0
