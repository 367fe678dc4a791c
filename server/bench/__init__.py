"""Benchmarks, one module per ``spikeball bench NAME``; each prints text and ends with one JSON line."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Annotated, Any

import tyro

from server.bench.bounce import BenchBounce as BenchBounce
from server.bench.bounce import run_bench_bounce
from server.bench.control import BenchControl as BenchControl
from server.bench.control import run_bench_control
from server.bench.history import BenchHistory as BenchHistory
from server.bench.history import run_bench_history
from server.bench.match import BenchMatch as BenchMatch
from server.bench.match import run_bench_match
from server.bench.physics import BenchPhysics as BenchPhysics
from server.bench.physics import run_bench_physics
from server.bench.strike import BenchStrike as BenchStrike
from server.bench.strike import run_bench_strike
from server.bench.viewer import BenchViewer as BenchViewer
from server.bench.viewer import run_bench_viewer
from server.bench.zenoh_stream import BenchZenoh as BenchZenoh
from server.bench.zenoh_stream import run_bench_zenoh

BenchCommand = (
    Annotated[BenchPhysics, tyro.conf.subcommand("physics")]
    | Annotated[BenchBounce, tyro.conf.subcommand("bounce")]
    | Annotated[BenchControl, tyro.conf.subcommand("control")]
    | Annotated[BenchStrike, tyro.conf.subcommand("strike")]
    | Annotated[BenchHistory, tyro.conf.subcommand("history")]
    | Annotated[BenchZenoh, tyro.conf.subcommand("zenoh")]
    | Annotated[BenchMatch, tyro.conf.subcommand("match")]
    | Annotated[BenchViewer, tyro.conf.subcommand("viewer")]
)

_RUNNERS: dict[type, Callable[[Any], int]] = {
    BenchPhysics: run_bench_physics,
    BenchBounce: run_bench_bounce,
    BenchControl: run_bench_control,
    BenchStrike: run_bench_strike,
    BenchHistory: run_bench_history,
    BenchZenoh: run_bench_zenoh,
    BenchMatch: run_bench_match,
    BenchViewer: run_bench_viewer,
}


@dataclass(frozen=True, kw_only=True)
class Bench:
    """Measure a figure of the project (``spikeball bench NAME --help`` for each)."""

    which: tyro.conf.OmitSubcommandPrefixes[BenchCommand]
    """The benchmark to run."""

    def check(self) -> None:
        """Raise ``ValueError`` naming the first bad field of the benchmark."""
        self.which.check()


def run_bench(cmd: Bench) -> int:
    """Run the benchmark `cmd.which`."""
    return _RUNNERS[type(cmd.which)](cmd.which)
