"""The ``spikeball`` command line: help, the MJCF export, bad input."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest

from server.cli import main


def _spikeball(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "server.cli", *args], capture_output=True, text=True, timeout=timeout
    )


def test_help_lists_every_subcommand():
    out = _spikeball("--help")
    assert out.returncode == 0
    for name in ("model", "demo", "bench-physics"):
        assert name in out.stdout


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
    with pytest.raises(ValueError, match="`out` must end in .xml"):
        main(["model", "--out", str(tmp_path / "arena.txt")])
    assert not (tmp_path / "arena.txt").exists()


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
