"""The ``spikeball`` command line: help, the MJCF export, bad input."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from server.cli import main


def _spikeball(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "server.cli", *args], capture_output=True, text=True, timeout=timeout
    )


def test_help_lists_every_subcommand_and_every_benchmark():
    out = _spikeball("--help")
    assert out.returncode == 0
    for name in ("run", "model", "demo", "bench"):
        assert name in out.stdout
    out = _spikeball("bench", "--help")
    assert out.returncode == 0
    choices = re.search(r"\{([a-z,]+)\}", out.stdout)
    names = {"physics", "bounce", "control", "strike", "history", "zenoh", "match"}
    assert choices is not None and names <= set(choices[1].split(","))
    assert "bench-physics" not in out.stdout


def test_python_dash_m_server_is_the_command_line():
    out = subprocess.run(
        [sys.executable, "-m", "server", "bench", "physics", "--help"],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert out.returncode == 0 and "--steps" in out.stdout


def test_model_writes_mjcf_that_plain_mujoco_loads_in_another_process(tmp_path, mj_model):
    path = tmp_path / "arena.xml"
    assert main(["model", "--out", str(path)]) == 0
    # A separate interpreter with nothing but mujoco: the file must stand alone.
    check = textwrap.dedent(
        f"""
        import json, mujoco
        m = mujoco.MjModel.from_xml_path({str(path)!r})
        d = mujoco.MjData(m)
        mujoco.mj_step(m, d)
        print(json.dumps([m.nbody, m.ngeom, m.nq, m.nu, m.nmesh, m.key("ready").id]))
        """
    )
    out = subprocess.run(
        [sys.executable, "-c", check], capture_output=True, text=True, timeout=60, cwd=tmp_path
    )
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout) == [
        mj_model.nbody,
        mj_model.ngeom,
        mj_model.nq,
        mj_model.nu,
        mj_model.nmesh,
        0,
    ]


def test_model_rejects_an_output_that_is_not_xml(tmp_path, capsys):
    assert main(["model", "--out", str(tmp_path / "arena.txt")]) == 2
    assert "--out must end in .xml" in capsys.readouterr().err
    assert not (tmp_path / "arena.txt").exists()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["demo", "--seconds", "0"],
            "spikeball demo: --seconds must be in [0.001, 600.0], got 0.0",
        ),
        (["demo", "--drop-height", "9"], "--drop-height must be in [0.3, 5.0], got 9.0"),
        (
            ["bench", "physics", "--steps", "0"],
            "spikeball bench physics: --steps must be an integer",
        ),
        (["bench", "history", "--seeks", "0"], "--seeks must be an integer in [1, 10000], got 0"),
        (["bench", "control", "--robot", "4"], "--robot must be an integer in [0, 3], got 4"),
        (["bench", "strike", "--drops", "-1"], "--drops must be an integer in [1, 100000]"),
        (["bench", "strike", "--lead", "3"], "--lead must be a number in [0, 2] [s], got 3.0"),
        (["bench", "bounce", "--paddle-drop", "nan"], "--paddle-drop must be in [0.05, 2.0]"),
        (["bench", "match", "--seconds", "0"], "--seconds must be in [0.5, 3600.0], got 0.0"),
        (["run", "--max-sim-time", "-1"], "spikeball run: --max-sim-time must be in"),
        (
            ["model", "--out", "/no/such/folder/a.xml"],
            "--out folder '/no/such/folder' does not exist",
        ),
        (
            ["run", "--seed", "abc"],
            "spikeball run: Error parsing --seed: invalid literal for int()",
        ),
        (["run", "--warp-speed", "9"], "spikeball run: Unrecognized options: --warp-speed"),
        (
            ["bench", "nope"],
            "Available subcommands: physics, bounce, control, strike, history, zenoh, match",
        ),
    ],
)
def test_every_command_rejects_a_bad_option_in_one_line_with_exit_code_2(args, message):
    out = _spikeball(*args)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], out.stderr
    assert "Traceback" not in out.stderr and out.stdout == ""


def test_unknown_option_is_rejected_naming_it():
    out = _spikeball("demo", "--no-such-option", "3")
    assert out.returncode != 0
    assert "no-such-option" in out.stderr + out.stdout


def test_demo_prints_the_net_bounce():
    out = _spikeball("demo", "--seconds", "1.5")
    assert out.returncode == 0, out.stderr
    assert "ball touches net" in out.stdout
    assert "first rebound off the net" in out.stdout


def test_bench_physics_ends_with_one_json_line():
    out = _spikeball("bench", "physics", "--steps", "200", "--repeats", "1")
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout.strip().splitlines()[-1])
    assert summary["bench"] == "physics" and summary["steps_per_s_pd"] > 0


def test_bench_physics_measures_processes_stepping_at_once_against_one_alone():
    out = _spikeball("bench", "physics", "--steps", "200", "--repeats", "2", "--processes", "2")
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout.strip().splitlines()[-1])
    alone, together = summary["steps_per_s_one_alone"], summary["steps_per_s_all_at_once"]
    assert len(alone) == len(together) == len(summary["parallel_speedups"]) == 2
    assert all(a > 0 and t > 0 for a, t in zip(alone, together, strict=True))
    expected = [t / a for a, t in zip(alone, together, strict=True)]
    assert np.allclose(summary["parallel_speedups"], expected, rtol=1e-2)
    assert "2 processes at once" in out.stdout


def test_run_plays_a_short_game_and_its_summary_is_what_its_event_file_says(tmp_path):
    events = tmp_path / "events.jsonl"
    out = _spikeball(
        "run", "--seed", "2", "--points-to-win", "2", "--events", str(events), timeout=300
    )
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout.strip().splitlines()[-1])
    lines = [json.loads(line) for line in events.read_text().splitlines()]
    # The results of attempts still open when the game ends follow its game_over.
    end = next(e for e in reversed(lines) if e["type"] != "attempt_result")
    assert lines[0]["type"] == "serve" and end["type"] == "game_over"
    kinds = [e["type"] for e in lines]
    points = [e for e in lines if e["type"] == "point"]
    results = [e for e in lines if e["type"] == "attempt_result"]
    assert summary["games_finished"] == 1
    assert summary["scores"] == [end["score"]] == [points[-1]["score"]]
    assert max(end["score"]) >= 2 and abs(end["score"][0] - end["score"][1]) >= 2
    assert summary["points"] == len(points) == sum(end["score"])
    assert summary["touches"] == kinds.count("touch")
    assert summary["rallies"] == sum(1 for e in lines if e["type"] == "serve" and e["attempt"] == 1)
    # Every attempt has a result, but an attempt re-planned before its touch (superseded).
    assert summary["attempts"] == len(results) <= kinds.count("attempt")
    assert summary["hit_success_rate"] == round(
        sum(r["success"] for r in results) / len(results), 4
    )
    assert summary["point_reasons"] == {
        r: sum(1 for p in points if p["reason"] == r) for r in {p["reason"] for p in points}
    }
    assert summary["sim_seconds"] + 5e-4 >= lines[-1]["time"] > summary["sim_seconds"] - 0.01
    assert summary["realtime_factor"] == pytest.approx(
        summary["sim_seconds"] / summary["wall_seconds"], rel=0.01
    )
    assert out.stderr.count(" point ") == len(points)  # Progress: one line per point.


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--ball-speed", "5"], r"--ball-speed must be in [0.25, 3.0], got 5.0"),
        (["--pass-probability", "1.5"], r"--pass-probability must be in [0.0, 1.0]"),
        (["--points-to-win", "0"], r"--points-to-win must be an integer in [1, 99]"),
        (["--games", "0"], r"--games must be an integer in [1, 10000]"),
    ],
)
def test_run_rejects_out_of_range_values_naming_option_and_range(args, message, tmp_path):
    events = tmp_path / "events.jsonl"
    out = _spikeball("run", *args, "--events", str(events))
    assert out.returncode == 2
    assert message in out.stderr and "nothing started" in out.stderr
    assert not events.exists()


def test_run_rejects_an_unknown_option():
    out = _spikeball("run", "--warp-speed", "9")
    assert out.returncode != 0 and "warp-speed" in out.stdout + out.stderr


def test_bench_zenoh_measures_a_subscriber_in_another_process_and_ends_with_json():
    out = _spikeball("bench", "zenoh", "--seconds", "1", timeout=120)
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout.strip().splitlines()[-1])
    assert summary["bench"] == "zenoh" and summary["messages"] > 0 and summary["lost"] >= 0
    assert 0.0 < summary["publish_share"] < 1.0 and summary["latency_ms_median"] > 0.0
    assert 0.0 < summary["match_cpu_cores"] < 2.0  # This process's CPU per wall second.
