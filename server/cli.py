"""spikeball: the command line.

Every subcommand is a frozen dataclass; tyro turns their fields into options and ``--help``.
Each dataclass checks its own fields (``check``, called once argv is parsed); a bad value ends the
command with exit code 2 and one line naming the option and what it allows, before anything starts.
"""

from __future__ import annotations

import contextlib
import io
import re
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import tyro

from server.bench import Bench, run_bench
from server.demo import Demo, run_demo
from server.router import Router, run_router
from server.run import Run, run_matches
from server.serve import Serve, run_serve
from server.serve_match import ServeMatch, run_serve_match
from server.viewer.app import View, run_view
from server.watch import Watch, run_watch


@dataclass(frozen=True, kw_only=True)
class Model:
    """Write the arena as MJCF that plain ``mujoco.MjModel.from_xml_path`` loads."""

    out: Path = Path("spikeball_arena.xml")
    """Output MJCF file (.xml, in an existing folder)."""

    def check(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        if self.out.suffix.lower() != ".xml":
            raise ValueError(f"`out` must end in .xml, got {str(self.out)!r}")
        if not self.out.parent.is_dir():
            raise ValueError(f"`out` folder {str(self.out.parent)!r} does not exist")


def run_model(cmd: Model) -> int:
    """Write the arena MJCF to `cmd.out`."""
    from sim.export import write_mjcf

    path = write_mjcf(cmd.out)
    print(f"wrote {path} (open it with `python -m mujoco.viewer --mjcf={path}`)")
    return 0


Command = (
    Annotated[Run, tyro.conf.subcommand("run")]
    | Annotated[Serve, tyro.conf.subcommand("serve")]
    | Annotated[ServeMatch, tyro.conf.subcommand("match")]
    | Annotated[View, tyro.conf.subcommand("view")]
    | Annotated[Watch, tyro.conf.subcommand("watch")]
    | Annotated[Router, tyro.conf.subcommand("router")]
    | Annotated[Model, tyro.conf.subcommand("model")]
    | Annotated[Demo, tyro.conf.subcommand("demo")]
    | Annotated[Bench, tyro.conf.subcommand("bench")]
)

RUNNERS: dict[type, Callable[[Any], int]] = {
    Run: run_matches,
    Serve: run_serve,
    ServeMatch: run_serve_match,
    View: run_view,
    Watch: run_watch,
    Router: run_router,
    Model: run_model,
    Demo: run_demo,
    Bench: run_bench,
}


def compute_usage_message(exc: ValueError) -> str:
    """A validation message with field names (```name```) spelled as options (``--name``)."""
    return re.sub(r"`(\w+)`", lambda m: "--" + m.group(1).replace("_", "-"), str(exc))


def compute_parse_message(text: str) -> str:
    """One line from tyro's boxed parse error: its message and the option's help line."""
    # The box's parts (title, message, help, hint) are between rules; a wrapped line is rejoined.
    parts: list[list[str]] = [[]]
    for raw in text.splitlines():
        line = raw.strip().strip("│").strip()
        if not line or raw.strip()[:1] in "╭╰" or not line.strip("─ "):
            parts.append([])
        else:
            parts[-1].append(line)
    lines = []
    for part in filter(None, parts):
        if "helptext" in part[0].lower():  # "Argument helptext:", then the option's line.
            lines += part[1:2]
        elif not part[0].startswith("For full"):
            lines.append(" ".join(part))
    body = [line for line in lines if not line.endswith("error")] or lines or ["bad arguments"]
    return "; ".join(body[:2]) + "; nothing started"


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``spikeball`` console script; returns the exit code."""
    args = list(sys.argv[1:] if argv is None else argv)
    name = " ".join(a for a in args[:2] if not a.startswith("-")) or "spikeball"
    errors = io.StringIO()
    try:
        with contextlib.redirect_stderr(errors):
            cmd = tyro.cli(Command, args=args, prog="spikeball")
    except SystemExit as exc:
        if exc.code not in (0, None):
            print(f"spikeball {name}: {compute_parse_message(errors.getvalue())}", file=sys.stderr)
        else:
            sys.stderr.write(errors.getvalue())
        return int(exc.code or 0)
    try:
        cmd.check()
    except ValueError as exc:
        print(f"spikeball {name}: {compute_usage_message(exc)}; nothing started", file=sys.stderr)
        return 2
    return RUNNERS[type(cmd)](cmd)


if __name__ == "__main__":
    sys.exit(main())
