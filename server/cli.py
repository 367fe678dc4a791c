"""spikeball: the command line.

Every subcommand is a frozen dataclass; tyro turns their fields into options and ``--help``.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

import tyro

from server.bench import BenchBounce, BenchPhysics, run_bench_bounce, run_bench_physics
from server.bench_control import BenchControl, run_bench_control
from server.bench_match import BenchHistory, run_bench_history
from server.bench_strike import BenchStrike, run_bench_strike
from server.demo import Demo, run_demo
from server.run import Run, run_matches


@dataclass(frozen=True, kw_only=True)
class Model:
    """Write the arena as MJCF that plain ``mujoco.MjModel.from_xml_path`` loads."""

    out: Path = Path("spikeball_arena.xml")
    """Output MJCF file."""


def run_model(cmd: Model) -> int:
    """Write the arena MJCF to `cmd.out`."""
    from sim.export import write_mjcf

    path = write_mjcf(cmd.out)
    print(f"wrote {path} (open it with `python -m mujoco.viewer --mjcf={path}`)")
    return 0


Command = (
    Annotated[Run, tyro.conf.subcommand("run")]
    | Annotated[Model, tyro.conf.subcommand("model")]
    | Annotated[Demo, tyro.conf.subcommand("demo")]
    | Annotated[BenchPhysics, tyro.conf.subcommand("bench-physics")]
    | Annotated[BenchBounce, tyro.conf.subcommand("bench-bounce")]
    | Annotated[BenchStrike, tyro.conf.subcommand("bench-strike")]
    | Annotated[BenchControl, tyro.conf.subcommand("bench-control")]
    | Annotated[BenchHistory, tyro.conf.subcommand("bench-history")]
)


RUNNERS = {
    Run: run_matches,
    Model: run_model,
    Demo: run_demo,
    BenchPhysics: run_bench_physics,
    BenchBounce: run_bench_bounce,
    BenchStrike: run_bench_strike,
    BenchControl: run_bench_control,
    BenchHistory: run_bench_history,
}


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``spikeball`` console script."""
    args = list(sys.argv[1:] if argv is None else argv)
    # `spikeball bench NAME` is spelled as two words; tyro sees one subcommand `bench-NAME`.
    if len(args) >= 2 and args[0] == "bench" and not args[1].startswith("-"):
        args = [f"bench-{args[1]}", *args[2:]]
    cmd = tyro.cli(Command, args=args, prog="spikeball")  # type: ignore[arg-type]
    return RUNNERS[type(cmd)](cmd)


if __name__ == "__main__":
    sys.exit(main())
