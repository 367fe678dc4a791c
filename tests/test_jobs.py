"""``spikeball run --seeds A-B --jobs N``: the seeds in worker processes play what one job plays."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from server.cli import main

_WALL = ("wall_seconds", "realtime_factor")


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "server", "run", *args],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip


def test_run_seeds_in_two_jobs_gives_the_summaries_and_events_of_one_job(tmp_path):
    common = ("--seeds", "1-2", "--points-to-win", "1", "--max-sim-time", "3")
    outs = {}
    for jobs in ("1", "2"):
        out = _run(*common, "--jobs", jobs, "--events", str(tmp_path / f"jobs{jobs}.jsonl"))
        assert out.returncode == 0, out.stderr
        assert len(out.stderr.strip().splitlines()) == 2  # One line per seed.
        outs[jobs] = json.loads(out.stdout.strip().splitlines()[-1])
    one, two = outs["1"], outs["2"]
    assert (one["jobs"], two["jobs"], one["seeds"]) == (1, 2, [1, 2])
    assert [s["seed"] for s in one["per_seed"]] == [1, 2]
    strip = [{k: v for k, v in s.items() if k not in _WALL} for s in one["per_seed"]]
    assert strip == [{k: v for k, v in s.items() if k not in _WALL} for s in two["per_seed"]]
    assert one["touches"] == sum(s["touches"] for s in one["per_seed"]) > 0
    assert one["scores"] == [score for s in one["per_seed"] for score in s["scores"]]
    text = (tmp_path / "jobs1.jsonl").read_text()
    assert text == (tmp_path / "jobs2.jsonl").read_text()
    seeds = [json.loads(line)["seed"] for line in text.splitlines()]
    assert seeds == sorted(seeds) and set(seeds) == {1, 2}  # Tagged, seed by seed.


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--seeds", "5-2"], "--seeds must be A-B with 0 <= A <= B"),
        (["--seeds", "1-x"], "--seeds must be A-B"),
        (["--jobs", "0"], "--jobs must be an integer in [1, 64], got 0"),
        (["--seeds", "1-2", "--seed", "0"], "--seeds and --seed exclude each other"),
        (["--jobs", "2"], "--jobs 2 needs --seeds"),
    ],
)
def test_run_rejects_bad_seeds_or_jobs_naming_the_option(args, message, capsys, tmp_path):
    events = tmp_path / "events.jsonl"
    assert main(["run", *args, "--events", str(events)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0] and err[0].startswith("spikeball run: "), err
    assert not events.exists()
